// EGL: a desktop OpenGL (compatibility profile) context with no window. The
// display is the first that initialises of: an EGL device that is not Mesa's
// software device (a GPU), Mesa's surfaceless platform (llvmpipe), Mesa's
// software device. libEGL.so.1 (glvnd) is opened at run time; the constants
// are EGL's (EGL/egl.h, EGL/eglext.h), so there is no build dependency.
#include <dlfcn.h>

#include <cstdint>
#include <cstdlib>
#include <string>
#include <vector>

#include "symx/render/gl_context.h"
#include "symx/render/scene.h"

namespace symx {
namespace {

using EGLint = std::int32_t;
using EGLBoolean = unsigned;
using EGLenum = unsigned;
using Handle = void*;  // EGLDisplay, EGLConfig, EGLContext, EGLSurface, EGLDeviceEXT

constexpr EGLint kNone = 0x3038, kSuccess = 0x3000, kExtensions = 0x3055;
constexpr EGLint kSurfaceType = 0x3033, kPbufferBit = 0x0001, kRenderableType = 0x3040, kOpenGlBit = 0x0008;
constexpr EGLint kRedSize = 0x3024, kGreenSize = 0x3023, kBlueSize = 0x3022, kAlphaSize = 0x3021;
constexpr EGLint kDepthSize = 0x3025, kStencilSize = 0x3026, kWidth = 0x3057, kHeight = 0x3056;
constexpr EGLint kProfileMask = 0x30FD, kCompatibilityProfileBit = 0x0002;
constexpr EGLint kDrmDeviceFile = 0x3233;  // EGL_DRM_DEVICE_FILE_EXT
constexpr EGLenum kOpenGlApi = 0x30A2;
constexpr EGLenum kPlatformDevice = 0x313F, kPlatformSurfacelessMesa = 0x31DD;
constexpr unsigned kGlRenderer = 0x1F01;
const Handle kNoHandle = nullptr;  // EGL_NO_DISPLAY, EGL_NO_CONTEXT, EGL_NO_SURFACE, EGL_DEFAULT_DISPLAY

// libgl1-mesa-dri: Mesa's EGL finds llvmpipe in swrast_dri.so (libegl-mesa0 does not depend on it)
const char* const kPackages = "(apt-get install libegl1 libegl-mesa0 libgl1-mesa-dri)";

struct Egl {
  void* lib = nullptr;
  Handle (*get_proc)(const char*) = nullptr;
  EGLint (*get_error)() = nullptr;
  const char* (*query_string)(Handle, EGLint) = nullptr;
  EGLBoolean (*initialize)(Handle, EGLint*, EGLint*) = nullptr;
  EGLBoolean (*bind_api)(EGLenum) = nullptr;
  EGLBoolean (*choose_config)(Handle, const EGLint*, Handle*, EGLint, EGLint*) = nullptr;
  Handle (*create_context)(Handle, Handle, Handle, const EGLint*) = nullptr;
  EGLBoolean (*destroy_context)(Handle, Handle) = nullptr;
  Handle (*create_pbuffer)(Handle, Handle, const EGLint*) = nullptr;
  EGLBoolean (*destroy_surface)(Handle, Handle) = nullptr;
  EGLBoolean (*make_current)(Handle, Handle, Handle, Handle) = nullptr;
  // client extensions (eglGetProcAddress)
  Handle (*get_platform_display)(EGLenum, Handle, const EGLint*) = nullptr;
  EGLBoolean (*query_devices)(EGLint, Handle*, EGLint*) = nullptr;
  const char* (*query_device_string)(Handle, EGLint) = nullptr;
};

template <typename F>
void Resolve(void* lib, const char* name, F* f) {
  *f = reinterpret_cast<F>(dlsym(lib, name));
}

// RTLD_LOCAL at first: if EGL fails and OSMesa takes over, MuJoCo's GL loader
// must not find eglGetProcAddress (it looks for it before OSMesa's)
const Egl& LoadEgl() {
  static const Egl api = [] {
    Egl a;
    // Mesa's EGL would print its own warnings to stderr before our one line
    setenv("EGL_LOG_LEVEL", "fatal", /*overwrite=*/0);
    a.lib = dlopen("libEGL.so.1", RTLD_NOW | RTLD_LOCAL);
    if (a.lib == nullptr) return a;
    Resolve(a.lib, "eglGetProcAddress", &a.get_proc);
    Resolve(a.lib, "eglGetError", &a.get_error);
    Resolve(a.lib, "eglQueryString", &a.query_string);
    Resolve(a.lib, "eglInitialize", &a.initialize);
    Resolve(a.lib, "eglBindAPI", &a.bind_api);
    Resolve(a.lib, "eglChooseConfig", &a.choose_config);
    Resolve(a.lib, "eglCreateContext", &a.create_context);
    Resolve(a.lib, "eglDestroyContext", &a.destroy_context);
    Resolve(a.lib, "eglCreatePbufferSurface", &a.create_pbuffer);
    Resolve(a.lib, "eglDestroySurface", &a.destroy_surface);
    Resolve(a.lib, "eglMakeCurrent", &a.make_current);
    if (a.get_proc != nullptr) {
      a.get_platform_display = reinterpret_cast<decltype(a.get_platform_display)>(a.get_proc("eglGetPlatformDisplayEXT"));
      a.query_devices = reinterpret_cast<decltype(a.query_devices)>(a.get_proc("eglQueryDevicesEXT"));
      a.query_device_string =
          reinterpret_cast<decltype(a.query_device_string)>(a.get_proc("eglQueryDeviceStringEXT"));
    }
    return a;
  }();
  return api;
}

std::string ErrorName(EGLint e) {
  static const char* const kNames[] = {"EGL_SUCCESS", "EGL_NOT_INITIALIZED", "EGL_BAD_ACCESS", "EGL_BAD_ALLOC",
                                       "EGL_BAD_ATTRIBUTE", "EGL_BAD_CONFIG", "EGL_BAD_CONTEXT",
                                       "EGL_BAD_CURRENT_SURFACE", "EGL_BAD_DISPLAY", "EGL_BAD_MATCH",
                                       "EGL_BAD_NATIVE_PIXMAP", "EGL_BAD_NATIVE_WINDOW", "EGL_BAD_PARAMETER",
                                       "EGL_BAD_SURFACE", "EGL_CONTEXT_LOST"};
  if (e >= kSuccess && e <= kSuccess + 14) return kNames[e - kSuccess];
  return "EGL error " + std::to_string(e);
}

bool HasWord(const char* list, const std::string& word) {
  if (list == nullptr) return false;
  const std::string s = std::string(" ") + list + " ";
  return s.find(" " + word + " ") != std::string::npos;
}

struct Display {
  Handle display = kNoHandle;
  std::string where;    // "EGL device 0 (/dev/dri/renderD128)", "surfaceless Mesa"
  std::string failure;  // when display is none: what was tried and how it failed
};

// Initialised once per process and kept (eglTerminate would pull the rug
// from under other renderers' contexts).
const Display& TheDisplay() {
  static const Display d = [] {
    const Egl& egl = LoadEgl();
    Display out;
    std::vector<std::string> tried;
    auto try_display = [&](EGLenum platform, Handle native, const std::string& where) {
      const Handle display = egl.get_platform_display(platform, native, nullptr);
      if (display == kNoHandle) {
        tried.push_back(where + ": eglGetPlatformDisplayEXT failed (" + ErrorName(egl.get_error()) + ")");
        return false;
      }
      EGLint major = 0, minor = 0;
      if (!egl.initialize(display, &major, &minor)) {
        tried.push_back(where + ": eglInitialize failed (" + ErrorName(egl.get_error()) + ")");
        return false;
      }
      out.display = display;
      out.where = where;
      return true;
    };
    const char* client = egl.query_string(kNoHandle, kExtensions);
    std::vector<Handle> devices(16);
    EGLint n = 0;
    if (egl.query_devices == nullptr || !HasWord(client, "EGL_EXT_platform_device") ||
        !egl.query_devices(static_cast<EGLint>(devices.size()), devices.data(), &n)) {
      n = 0;
    }
    std::vector<int> software;
    for (int i = 0; i < n; ++i) {
      const char* ext = egl.query_device_string(devices[i], kExtensions);
      if (HasWord(ext, "EGL_MESA_device_software")) {
        software.push_back(i);
        continue;
      }
      const char* file = HasWord(ext, "EGL_EXT_device_drm") ? egl.query_device_string(devices[i], kDrmDeviceFile) : nullptr;
      const std::string where = "EGL device " + std::to_string(i) + (file != nullptr ? std::string(" (") + file + ")" : "");
      if (try_display(kPlatformDevice, devices[i], where)) return out;
    }
    if (HasWord(client, "EGL_MESA_platform_surfaceless") &&
        try_display(kPlatformSurfacelessMesa, kNoHandle, "EGL surfaceless Mesa")) {
      return out;
    }
    for (int i : software) {
      if (try_display(kPlatformDevice, devices[i], "EGL software device " + std::to_string(i))) return out;
    }
    std::string failure;
    for (const auto& t : tried) failure += (failure.empty() ? "" : "; ") + t;
    if (tried.empty()) failure = "no EGL device and no surfaceless Mesa platform (no EGL vendor library?)";
    out.failure = failure;
    return out;
  }();
  return d;
}

class EglContext : public GlContext {
 public:
  EglContext() {
    const Egl& egl = LoadEgl();
    if (egl.lib == nullptr) {
      throw RenderError("--gl egl needs libEGL.so.1, which is not installed " + std::string(kPackages));
    }
    if (egl.get_error == nullptr || egl.query_string == nullptr || egl.initialize == nullptr ||
        egl.bind_api == nullptr || egl.choose_config == nullptr || egl.create_context == nullptr ||
        egl.destroy_context == nullptr || egl.create_pbuffer == nullptr || egl.destroy_surface == nullptr ||
        egl.make_current == nullptr || egl.get_platform_display == nullptr) {
      throw RenderError("--gl egl: libEGL.so.1 lacks EGL 1.4 functions or eglGetPlatformDisplayEXT " +
                        std::string(kPackages));
    }
    const Display& d = TheDisplay();
    if (d.display == kNoHandle) {
      throw RenderError("--gl egl: no EGL display: " + d.failure + " " + kPackages);
    }
    display_ = d.display;
    where_ = d.where;
    if (!egl.bind_api(kOpenGlApi)) Fail("eglBindAPI(EGL_OPENGL_API) failed");
    const EGLint config_attributes[] = {kSurfaceType, kPbufferBit, kRenderableType, kOpenGlBit,
                                        kRedSize, 8, kGreenSize, 8, kBlueSize, 8, kAlphaSize, 8,
                                        kDepthSize, 24, kStencilSize, 8, kNone};
    Handle config = kNoHandle;
    EGLint configs = 0;
    if (!egl.choose_config(display_, config_attributes, &config, 1, &configs) || configs < 1) {
      Fail("no config (RGBA8, depth 24, stencil 8, pbuffer, desktop OpenGL)");
    }
    // the compatibility profile: MuJoCo 2.2 draws with fixed-function OpenGL
    const EGLint context_attributes[] = {kProfileMask, kCompatibilityProfileBit, kNone};
    context_ = egl.create_context(display_, config, kNoHandle, context_attributes);
    if (context_ == kNoHandle) Fail("eglCreateContext (desktop OpenGL, compatibility profile) failed");
    // MuJoCo draws into its own FBO; a 1x1 pbuffer where contexts cannot be surfaceless
    if (!HasWord(egl.query_string(display_, kExtensions), "EGL_KHR_surfaceless_context")) {
      const EGLint pbuffer_attributes[] = {kWidth, 1, kHeight, 1, kNone};
      surface_ = egl.create_pbuffer(display_, config, pbuffer_attributes);
      if (surface_ == kNoHandle) Fail("eglCreatePbufferSurface (1x1) failed");
    }
    if (!egl.make_current(display_, surface_, surface_, context_)) Fail("eglMakeCurrent failed");
    // from now on MuJoCo's GL loader must find eglGetProcAddress (promote the library to global)
    dlopen("libEGL.so.1", RTLD_NOW | RTLD_NOLOAD | RTLD_GLOBAL);
    using GetString = const unsigned char* (*)(unsigned);
    const auto get_string = reinterpret_cast<GetString>(egl.get_proc("glGetString"));
    const unsigned char* renderer = get_string != nullptr ? get_string(kGlRenderer) : nullptr;
    renderer_ = renderer != nullptr ? reinterpret_cast<const char*>(renderer) : "unknown renderer";
  }
  ~EglContext() override { Release(); }

  void MakeCurrent() override {
    const Egl& egl = LoadEgl();
    egl.bind_api(kOpenGlApi);  // per thread
    egl.make_current(display_, surface_, surface_, context_);
  }
  std::string Describe() const override { return where_ + ", " + renderer_; }
  GlBackend backend() const override { return GlBackend::kEgl; }

 private:
  [[noreturn]] void Fail(const std::string& what) {
    const std::string error = ErrorName(LoadEgl().get_error());
    Release();
    throw RenderError("--gl egl: " + what + " (" + error + ") on " + where_ + " " + kPackages);
  }
  void Release() {
    const Egl& egl = LoadEgl();
    if (context_ != kNoHandle) {
      egl.make_current(display_, kNoHandle, kNoHandle, kNoHandle);
      egl.destroy_context(display_, context_);
      context_ = kNoHandle;
    }
    if (surface_ != kNoHandle) {
      egl.destroy_surface(display_, surface_);
      surface_ = kNoHandle;
    }
  }

  Handle display_ = kNoHandle, context_ = kNoHandle, surface_ = kNoHandle;
  std::string where_, renderer_;
};

}  // namespace

std::unique_ptr<GlContext> MakeEglContext() { return std::make_unique<EglContext>(); }

}  // namespace symx
