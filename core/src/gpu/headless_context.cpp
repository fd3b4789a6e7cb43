#include "aspect/gpu/headless_context.h"

#include <epoxy/egl.h>
#include <epoxy/gl.h>

namespace aspect::gpu {
namespace {

std::string eglFailure(const char* what) {
  char code[32];
  std::snprintf(code, sizeof code, "0x%04x", unsigned(eglGetError()));
  return std::string("OpenGL through EGL: ") + what + " failed (EGL error " + code +
         "); drawing with --gpu needs Mesa's EGL (Debian: libegl1, libgl1-mesa-dri)";
}

}  // namespace

Expected<std::unique_ptr<HeadlessContext>> HeadlessContext::create() {
  if (!epoxy_has_egl_extension(EGL_NO_DISPLAY, "EGL_MESA_platform_surfaceless"))
    return Error{
        "OpenGL through EGL: the surfaceless platform (EGL_MESA_platform_surfaceless) "
        "is not available; drawing with --gpu needs Mesa's EGL (Debian: libegl1, "
        "libgl1-mesa-dri)"};
  EGLDisplay display =
      eglGetPlatformDisplayEXT(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (display == EGL_NO_DISPLAY) return Error{eglFailure("eglGetPlatformDisplayEXT")};
  EGLint major = 0, minor = 0;
  if (!eglInitialize(display, &major, &minor)) return Error{eglFailure("eglInitialize")};
  std::unique_ptr<HeadlessContext> result(new HeadlessContext);
  result->display_ = display;  // from here, the destructor terminates the display
  if (!eglBindAPI(EGL_OPENGL_API)) return Error{eglFailure("eglBindAPI(OpenGL)")};
  const EGLint attributes[] = {EGL_CONTEXT_MAJOR_VERSION,
                               3,
                               EGL_CONTEXT_MINOR_VERSION,
                               3,
                               EGL_CONTEXT_OPENGL_PROFILE_MASK,
                               EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                               EGL_NONE};
  EGLContext context = eglCreateContext(display, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attributes);
  if (context == EGL_NO_CONTEXT) return Error{eglFailure("eglCreateContext (OpenGL 3.3 core)")};
  result->context_ = context;
  if (Status s = result->makeCurrent(); !s) return s.error();
  return result;
}

HeadlessContext::~HeadlessContext() {
  if (!display_) return;
  eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  if (context_) eglDestroyContext(display_, context_);
  eglTerminate(display_);
}

Status HeadlessContext::makeCurrent() {
  if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_))
    return Error{eglFailure("eglMakeCurrent")};
  return {};
}

std::string HeadlessContext::description() const {
  const auto* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  const auto* version = reinterpret_cast<const char*>(glGetString(GL_VERSION));
  return std::string(renderer ? renderer : "?") + ", " + (version ? version : "?");
}

}  // namespace aspect::gpu
