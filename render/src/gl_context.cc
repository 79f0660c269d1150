// Which backend: --gl, MUJOCO_GL, OSMesa by default; auto tries EGL first.
#include "symx/render/gl_context.h"

#include <cstdlib>
#include <mutex>
#include <optional>

#include "symx/render/scene.h"

namespace symx {

bool ParseGlBackend(const std::string& text, GlBackend* backend) {
  if (text == "osmesa") {
    *backend = GlBackend::kOsMesa;
  } else if (text == "egl") {
    *backend = GlBackend::kEgl;
  } else if (text == "auto") {
    *backend = GlBackend::kAuto;
  } else {
    return false;
  }
  return true;
}

const char* GlBackendName(GlBackend backend) {
  switch (backend) {
    case GlBackend::kOsMesa:
      return "osmesa";
    case GlBackend::kEgl:
      return "egl";
    case GlBackend::kAuto:
      break;
  }
  return "auto";
}

GlBackend GlBackendFromEnvironment() {
  const char* value = std::getenv("MUJOCO_GL");
  if (value == nullptr || *value == '\0') return GlBackend::kOsMesa;
  GlBackend backend;
  if (!ParseGlBackend(value, &backend)) {
    throw RenderError(std::string("MUJOCO_GL=") + value +
                      ": symx renders headless; expected osmesa, egl or auto (or pass --gl)");
  }
  return backend;
}

std::unique_ptr<GlContext> MakeGlContext(GlBackend backend, int width, int height) {
  // MuJoCo 2.2's mjGladLoadGL resolves the GL functions once per process,
  // through the first *GetProcAddress it finds: the first backend's
  static std::mutex mutex;
  static std::optional<GlBackend> bound;
  std::lock_guard<std::mutex> lock(mutex);
  if (backend == GlBackend::kAuto && bound) backend = *bound;
  if (bound && backend != *bound) {
    throw RenderError(std::string("--gl ") + GlBackendName(backend) + ": this process already renders with " +
                      GlBackendName(*bound) +
                      ", and MuJoCo 2.2's GL loader keeps the first backend's functions (one backend per process)");
  }
  std::unique_ptr<GlContext> context;
  if (backend == GlBackend::kAuto) {
    try {
      context = MakeEglContext();
    } catch (const RenderError& egl) {
      try {
        context = MakeOsMesaContext(width, height);
      } catch (const RenderError& osmesa) {
        throw RenderError(std::string("--gl auto: neither backend works: ") + egl.what() + "; " + osmesa.what());
      }
    }
  } else if (backend == GlBackend::kEgl) {
    context = MakeEglContext();
  } else {
    context = MakeOsMesaContext(width, height);
  }
  bound = context->backend();
  return context;
}

}  // namespace symx
