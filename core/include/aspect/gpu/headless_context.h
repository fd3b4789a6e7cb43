#pragma once
// An OpenGL 3.3 core context without a window or an X server: EGL's surfaceless platform (Mesa;
// llvmpipe on a machine without a GPU). The command line and the tests draw through it; the
// editor's QOpenGLWidget provides its own context and the same renderer draws into that.

#include <memory>
#include <string>

#include "aspect/util/expected.h"

namespace aspect::gpu {

class HeadlessContext {
 public:
  // Fails (with EGL's reason) where no surfaceless EGL display or GL 3.3 core context exists.
  static Expected<std::unique_ptr<HeadlessContext>> create();
  ~HeadlessContext();
  HeadlessContext(const HeadlessContext&) = delete;
  HeadlessContext& operator=(const HeadlessContext&) = delete;

  // Makes the context current on the calling thread.
  Status makeCurrent();
  // GL_RENDERER and GL_VERSION, e.g. "llvmpipe (LLVM 15.0.6, 256 bits), 4.5 (Core Profile) Mesa".
  std::string description() const;

 private:
  HeadlessContext() = default;
  void* display_ = nullptr;
  void* context_ = nullptr;
};

}  // namespace aspect::gpu
