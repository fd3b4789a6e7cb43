#include "viewport/viewport_surface.h"

#include <QApplication>
#include <QEvent>
#include <QSurfaceFormat>
#include <QWidget>

namespace aspect::editor {

ViewportSurface::ViewportSurface(QWidget& receiver, std::function<void()> initialize,
                                 std::function<void()> paint)
    : QOpenGLWindow(QOpenGLWindow::NoPartialUpdate),
      receiver_(receiver),
      initialize_(std::move(initialize)),
      paint_(std::move(paint)) {
  // QPainter's OpenGL engine fills paths through the stencil buffer (the brush's outline, the
  // overlays' text), which the application's default format need not have.
  QSurfaceFormat format = QSurfaceFormat::defaultFormat();
  format.setStencilBufferSize(8);
  setFormat(format);
}

void ViewportSurface::initializeGL() {
  initialize_();
}

void ViewportSurface::paintGL() {
  paint_();
}

bool ViewportSurface::event(QEvent* event) {
  switch (event->type()) {
    case QEvent::MouseButtonPress:
    case QEvent::MouseButtonRelease:
    case QEvent::MouseButtonDblClick:
    case QEvent::MouseMove:
    case QEvent::Wheel:
    case QEvent::TabletPress:
    case QEvent::TabletMove:
    case QEvent::TabletRelease:
    case QEvent::KeyPress:
    case QEvent::KeyRelease:
    case QEvent::Enter:
    case QEvent::Leave:
    case QEvent::DragEnter:
    case QEvent::DragMove:
    case QEvent::DragLeave:
    case QEvent::Drop: {
      // Accepted or not as the receiver (or a parent it passed the event to) decides: an ignored
      // tablet event then comes back as a mouse event, as Qt does for any window.
      QApplication::sendEvent(&receiver_, event);
      return true;
    }
    default:
      return QOpenGLWindow::event(event);
  }
}

}  // namespace aspect::editor
