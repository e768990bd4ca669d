#include "hairsim/renderer/egl_context.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/gl.h>

#include <vector>

namespace hairsim {
namespace {

template <typename T>
T Proc(const char* name) {
  return reinterpret_cast<T>(eglGetProcAddress(name));
}

// A display on the first hardware EGL device (skipping Mesa's software one).
EGLDisplay DeviceDisplay() {
  auto query_devices = Proc<PFNEGLQUERYDEVICESEXTPROC>("eglQueryDevicesEXT");
  auto query_string = Proc<PFNEGLQUERYDEVICESTRINGEXTPROC>("eglQueryDeviceStringEXT");
  auto get_display = Proc<PFNEGLGETPLATFORMDISPLAYEXTPROC>("eglGetPlatformDisplayEXT");
  if (!query_devices || !get_display) return EGL_NO_DISPLAY;
  EGLDeviceEXT devices[16];
  EGLint count = 0;
  if (!query_devices(16, devices, &count)) return EGL_NO_DISPLAY;
  for (EGLint i = 0; i < count; ++i) {
    const char* ext = query_string ? query_string(devices[i], EGL_EXTENSIONS) : nullptr;
    if (ext && std::string(ext).find("EGL_MESA_device_software") != std::string::npos) continue;
    EGLDisplay d = get_display(EGL_PLATFORM_DEVICE_EXT, devices[i], nullptr);
    if (d != EGL_NO_DISPLAY) return d;
  }
  return EGL_NO_DISPLAY;
}

EGLDisplay SurfacelessDisplay() {
  auto get_display = Proc<PFNEGLGETPLATFORMDISPLAYEXTPROC>("eglGetPlatformDisplayEXT");
  if (!get_display) return EGL_NO_DISPLAY;
  return get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
}

Status Fail(const std::string& what) {
  return {StatusCode::kUnavailable, "egl: " + what + " (error 0x" + [] {
            char b[16];
            std::snprintf(b, sizeof b, "%x", eglGetError());
            return std::string(b);
          }() + ")"};
}

}  // namespace

Status EglContext::Create(const std::string& platform, std::unique_ptr<EglContext>* out) {
  if (platform != "auto" && platform != "device" && platform != "surfaceless")
    return InvalidArgument("render platform: must be auto, device or surfaceless");
  EGLDisplay display = EGL_NO_DISPLAY;
  std::string kind;
  if (platform != "surfaceless") {
    display = DeviceDisplay();
    kind = "device";
  }
  if (display == EGL_NO_DISPLAY && platform != "device") {
    display = SurfacelessDisplay();
    kind = "surfaceless";
  }
  if (display == EGL_NO_DISPLAY) return Fail("no " + platform + " EGL display");
  EGLint major = 0, minor = 0;
  if (!eglInitialize(display, &major, &minor)) return Fail("eglInitialize failed on " + kind);
  if (!eglBindAPI(EGL_OPENGL_API)) return Fail("eglBindAPI(OpenGL) failed");
  const EGLint config_attribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE,
                                   EGL_OPENGL_BIT, EGL_NONE};
  EGLConfig config = nullptr;
  EGLint nconfig = 0;
  // Surfaceless contexts need no config; pick one when offered.
  eglChooseConfig(display, config_attribs, &config, 1, &nconfig);
  const EGLint ctx_attribs[] = {EGL_CONTEXT_MAJOR_VERSION,
                                4,
                                EGL_CONTEXT_MINOR_VERSION,
                                5,
                                EGL_CONTEXT_OPENGL_PROFILE_MASK,
                                EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                                EGL_NONE};
  EGLContext ctx = eglCreateContext(display, nconfig > 0 ? config : EGL_NO_CONFIG_KHR,
                                    EGL_NO_CONTEXT, ctx_attribs);
  if (ctx == EGL_NO_CONTEXT) return Fail("no OpenGL 4.5 core context on " + kind);
  std::unique_ptr<EglContext> c(new EglContext());
  c->display_ = display;
  c->context_ = ctx;
  if (Status s = c->MakeCurrent(); !s.ok()) return s;
  const char* renderer = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
  c->description_ = kind + ":" + (renderer ? renderer : "?");
  c->Release();
  *out = std::move(c);
  return Status::Ok();
}

EglContext::~EglContext() {
  if (context_ != nullptr) {
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    eglDestroyContext(display_, context_);
  }
}

Status EglContext::MakeCurrent() {
  if (!eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_))
    return Fail("eglMakeCurrent failed");
  return Status::Ok();
}

void EglContext::Release() {
  eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
}

}  // namespace hairsim
