// OSMesa: a software (llvmpipe) context on an RGBA buffer in our memory.
#include <dlfcn.h>

#include <string>
#include <vector>

#include "symx/render/gl_context.h"
#include "symx/render/scene.h"

namespace symx {
namespace {

// The few OSMesa entry points we use, resolved from libOSMesa at run time.
// Constants from GL/osmesa.h and GL/gl.h (no build dependency on them).
constexpr unsigned kOsmesaRgba = 0x1908;  // OSMESA_RGBA == GL_RGBA
constexpr unsigned kGlUnsignedByte = 0x1401;
constexpr unsigned kGlRenderer = 0x1F01;
using CreateContextExt = void* (*)(unsigned format, int depth, int stencil, int accum, void* share);
using MakeCurrentFn = unsigned char (*)(void* ctx, void* buffer, unsigned type, int width, int height);
using DestroyContext = void (*)(void* ctx);
using GetProcAddress = void* (*)(const char* name);
using GetString = const unsigned char* (*)(unsigned name);

struct OsMesa {
  CreateContextExt create = nullptr;
  MakeCurrentFn make_current = nullptr;
  DestroyContext destroy = nullptr;
  GetProcAddress get_proc = nullptr;
};

const OsMesa& LoadOsMesa() {
  static const OsMesa api = [] {
    OsMesa a;
    // RTLD_GLOBAL: MuJoCo's GL loader then finds OSMesaGetProcAddress
    void* lib = dlopen("libOSMesa.so.8", RTLD_NOW | RTLD_GLOBAL);
    if (lib == nullptr) lib = dlopen("libOSMesa.so", RTLD_NOW | RTLD_GLOBAL);
    if (lib == nullptr) return a;
    a.create = reinterpret_cast<CreateContextExt>(dlsym(lib, "OSMesaCreateContextExt"));
    a.make_current = reinterpret_cast<MakeCurrentFn>(dlsym(lib, "OSMesaMakeCurrent"));
    a.destroy = reinterpret_cast<DestroyContext>(dlsym(lib, "OSMesaDestroyContext"));
    a.get_proc = reinterpret_cast<GetProcAddress>(dlsym(lib, "OSMesaGetProcAddress"));
    return a;
  }();
  return api;
}

class OsMesaContext : public GlContext {
 public:
  OsMesaContext(int width, int height)
      : width_(width), height_(height), buffer_(static_cast<std::size_t>(width) * height * 4) {
    const OsMesa& api = LoadOsMesa();
    if (api.create == nullptr || api.make_current == nullptr || api.destroy == nullptr || api.get_proc == nullptr) {
      throw RenderError("headless rendering needs libOSMesa.so.8, which is not installed (apt-get install libosmesa6-dev)");
    }
    context_ = api.create(kOsmesaRgba, 24, 8, 0, nullptr);
    if (context_ == nullptr) throw RenderError("OSMesaCreateContextExt failed: no OpenGL context for rendering");
    if (!api.make_current(context_, buffer_.data(), kGlUnsignedByte, width, height)) {
      api.destroy(context_);
      throw RenderError("OSMesaMakeCurrent failed for a " + std::to_string(width) + "x" + std::to_string(height) +
                        " buffer");
    }
    const auto get_string = reinterpret_cast<GetString>(api.get_proc("glGetString"));
    const unsigned char* renderer = get_string != nullptr ? get_string(kGlRenderer) : nullptr;
    renderer_ = renderer != nullptr ? reinterpret_cast<const char*>(renderer) : "unknown renderer";
  }
  ~OsMesaContext() override { LoadOsMesa().destroy(context_); }

  // the buffer is OSMesa's default framebuffer; MuJoCo draws into its own FBO
  void MakeCurrent() override {
    LoadOsMesa().make_current(context_, buffer_.data(), kGlUnsignedByte, width_, height_);
  }
  std::string Describe() const override { return "OSMesa, " + renderer_; }
  GlBackend backend() const override { return GlBackend::kOsMesa; }

 private:
  int width_, height_;
  std::vector<unsigned char> buffer_;
  void* context_ = nullptr;
  std::string renderer_;
};

}  // namespace

std::unique_ptr<GlContext> MakeOsMesaContext(int width, int height) {
  return std::make_unique<OsMesaContext>(width, height);
}

}  // namespace symx
