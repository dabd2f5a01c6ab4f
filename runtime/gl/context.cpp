#include "gl/context.hpp"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/gl.h>

#include <cstdlib>
#include <cstring>
#include <vector>

namespace relief::gl {

namespace {

const char* kInstallHint =
    "install Mesa's EGL and software renderer (apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri) "
    "or the NVIDIA driver's EGL library";

bool has_ext(const char* list, const char* name) {
  if (!list) return false;
  size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)); p += n)
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  return false;
}

// Creates a 4.5 core context on `dpy`; returns EGL_NO_CONTEXT and explains on failure.
EGLContext make_context(EGLDisplay dpy, std::string* why) {
  EGLint major = 0, minor = 0;
  if (!eglInitialize(dpy, &major, &minor)) {
    *why = "eglInitialize failed (0x" + std::to_string(eglGetError()) + ")";
    return EGL_NO_CONTEXT;
  }
  if (!eglBindAPI(EGL_OPENGL_API)) {
    *why = "the EGL implementation has no desktop OpenGL";
    eglTerminate(dpy);
    return EGL_NO_CONTEXT;
  }
  const EGLint cfg_attr[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
  EGLConfig cfg = nullptr;
  EGLint n = 0;
  bool no_config_ctx = has_ext(eglQueryString(dpy, EGL_EXTENSIONS), "EGL_KHR_no_config_context");
  if (!eglChooseConfig(dpy, cfg_attr, &cfg, 1, &n) || n < 1) {
    if (!no_config_ctx) {
      *why = "no EGL config supports desktop OpenGL";
      eglTerminate(dpy);
      return EGL_NO_CONTEXT;
    }
    cfg = nullptr;  // EGL_NO_CONFIG_KHR
  }
  const EGLint ctx_attr[] = {EGL_CONTEXT_MAJOR_VERSION, 4, EGL_CONTEXT_MINOR_VERSION, 5,
                             EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
  EGLContext ctx = eglCreateContext(dpy, cfg, EGL_NO_CONTEXT, ctx_attr);
  if (ctx == EGL_NO_CONTEXT) {
    *why = "the driver cannot create an OpenGL 4.5 core context";
    eglTerminate(dpy);
    return EGL_NO_CONTEXT;
  }
  if (!eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx)) {
    *why = "eglMakeCurrent without a surface failed (needs EGL_KHR_surfaceless_context)";
    eglDestroyContext(dpy, ctx);
    eglTerminate(dpy);
    return EGL_NO_CONTEXT;
  }
  return ctx;
}

}  // namespace

std::unique_ptr<HeadlessContext> HeadlessContext::create(std::string* error) {
  const char* client_ext = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
  if (!client_ext) {
    if (error) *error = std::string("EGL is not available: ") + kInstallHint;
    return nullptr;
  }
  auto get_platform_display =
      reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
  auto query_devices = reinterpret_cast<PFNEGLQUERYDEVICESEXTPROC>(eglGetProcAddress("eglQueryDevicesEXT"));
  if (!get_platform_display) {
    if (error) *error = std::string("EGL lacks eglGetPlatformDisplayEXT: ") + kInstallHint;
    return nullptr;
  }
  const char* only = std::getenv("RELIEF_EGL_PLATFORM");
  if (only && !*only) only = nullptr;
  if (only && std::strcmp(only, "device") != 0 && std::strcmp(only, "surfaceless") != 0) {
    if (error) *error = std::string("RELIEF_EGL_PLATFORM=") + only + ": expected device or surfaceless (unset: try both)";
    return nullptr;
  }
  std::string tried;
  auto attempt = [&](const char* name, EGLDisplay dpy) -> std::unique_ptr<HeadlessContext> {
    if (dpy == EGL_NO_DISPLAY) return nullptr;
    std::string why;
    EGLContext ctx = make_context(dpy, &why);
    if (ctx == EGL_NO_CONTEXT) {
      tried += std::string(tried.empty() ? "" : "; ") + name + ": " + why;
      return nullptr;
    }
    std::unique_ptr<HeadlessContext> c(new HeadlessContext());
    c->display_ = dpy;
    c->context_ = ctx;
    c->platform_ = name;
    return c;
  };
  // NVIDIA: one display per GPU device. Mesa also lists a software device here; prefer hardware.
  if ((!only || std::strcmp(only, "device") == 0) && query_devices && has_ext(client_ext, "EGL_EXT_platform_device")) {
    EGLDeviceEXT devices[16];
    EGLint count = 0;
    if (query_devices(16, devices, &count)) {
      auto query_string = reinterpret_cast<PFNEGLQUERYDEVICESTRINGEXTPROC>(eglGetProcAddress("eglQueryDeviceStringEXT"));
      for (EGLint i = 0; i < count; ++i) {
        const char* exts = query_string ? query_string(devices[i], EGL_EXTENSIONS) : nullptr;
        if (has_ext(exts, "EGL_MESA_device_software")) continue;  // Mesa's software device: use surfaceless
        if (auto c = attempt("device", get_platform_display(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr))) return c;
      }
    }
  }
  if ((!only || std::strcmp(only, "surfaceless") == 0) && has_ext(client_ext, "EGL_MESA_platform_surfaceless")) {
    if (auto c = attempt("surfaceless", get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr)))
      return c;
  }
  if (error) {
    *error = "cannot create a headless OpenGL 4.5 core context";
    if (!tried.empty()) *error += " (" + tried + ")";
    if (only && tried.empty())
      *error += std::string(": RELIEF_EGL_PLATFORM=") + only + " and EGL offers no " + only +
                " platform here (unset it to try both)";
    else
      *error += std::string(": ") + kInstallHint;
  }
  return nullptr;
}

HeadlessContext::~HeadlessContext() {
  auto dpy = static_cast<EGLDisplay>(display_);
  eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
  eglDestroyContext(dpy, static_cast<EGLContext>(context_));
  eglTerminate(dpy);
}

std::string HeadlessContext::renderer() const {
  const GLubyte* s = glGetString(GL_RENDERER);
  return s ? reinterpret_cast<const char*>(s) : "?";
}
std::string HeadlessContext::version() const {
  const GLubyte* s = glGetString(GL_VERSION);
  return s ? reinterpret_cast<const char*>(s) : "?";
}
bool HeadlessContext::is_software() const {
  std::string r = renderer();
  return r.find("llvmpipe") != std::string::npos || r.find("softpipe") != std::string::npos;
}

}  // namespace relief::gl
