#pragma once
// The native OpenGL window the viewport draws into, hosted in a container widget.
//
// Why not a QOpenGLWidget: Qt composes a QOpenGLWidget with the rest of the main window on every
// frame (the whole window drawn again as textures, then swapped), which on a CPU rasteriser costs
// more than drawing the model. Measured under Xvfb with llvmpipe, a 1280 x 800 view that only
// clears: 42 frames a second as a QOpenGLWidget in a main window with docks, 171 as a window of
// its own. So the viewport's pixels go straight to their own window, and only it is swapped.
//
// This class only draws and passes input on: every mouse, wheel, tablet, key, enter/leave and
// drag-and-drop event goes to the receiver widget (the Viewport) as if it had arrived there, at
// the same position (the surface fills the receiver exactly); what the viewport ignores goes on
// to its parents as Qt sends any widget's (a dropped file reaches the main window).

#include <QOpenGLWindow>

#include <functional>

class QWidget;

namespace aspect::editor {

class ViewportSurface : public QOpenGLWindow {
  Q_OBJECT

 public:
  ViewportSurface(QWidget& receiver, std::function<void()> initialize, std::function<void()> paint);

 protected:
  void initializeGL() override;
  void paintGL() override;
  bool event(QEvent* event) override;

 private:
  QWidget& receiver_;
  std::function<void()> initialize_, paint_;
};

}  // namespace aspect::editor
