#include "headless_gl.hpp"

#include <EGL/egl.h>

#include <cstdio>
#include <cstdlib>

namespace reldyn::sim {

namespace {

std::string egl_failure(const char* call) {
  char b[160];
  std::snprintf(b, sizeof(b), "no headless OpenGL: %s failed (EGL error 0x%04x; needs libegl-mesa0 and libgl1-mesa-dri)", call,
                static_cast<unsigned>(eglGetError()));
  return b;
}

struct EglContext {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  std::string error;
  EglContext() {
    setenv("EGL_PLATFORM", "surfaceless", 0);
    display = eglGetDisplay(EGL_DEFAULT_DISPLAY);
    if (display == EGL_NO_DISPLAY) {
      error = egl_failure("eglGetDisplay");
      return;
    }
    if (!eglInitialize(display, nullptr, nullptr)) {
      error = egl_failure("eglInitialize");
      return;
    }
    const EGLint attributes[] = {EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8, EGL_ALPHA_SIZE, 8,
                                 EGL_DEPTH_SIZE, 24, EGL_STENCIL_SIZE, 8, EGL_COLOR_BUFFER_TYPE, EGL_RGB_BUFFER,
                                 EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLConfig config;
    EGLint n = 0;
    if (!eglChooseConfig(display, attributes, &config, 1, &n) || n < 1) {
      error = egl_failure("eglChooseConfig");
      return;
    }
    eglBindAPI(EGL_OPENGL_API);
    context = eglCreateContext(display, config, EGL_NO_CONTEXT, nullptr);
    if (context == EGL_NO_CONTEXT) {
      error = egl_failure("eglCreateContext");
      return;
    }
    if (!eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context)) error = egl_failure("eglMakeCurrent");
  }
  ~EglContext() {
    if (context != EGL_NO_CONTEXT) eglDestroyContext(display, context);
    if (display != EGL_NO_DISPLAY) eglTerminate(display);
  }
};

}  // namespace

const std::string& headless_gl_error() {
  static const EglContext context;
  return context.error;
}

}  // namespace reldyn::sim
