// The headless OpenGL context MuJoCo's renderer draws in (docs/render.md,
// "Backends"): OSMesa (libOSMesa.so.8) or EGL (libEGL.so.1: an EGL device, a
// GPU where there is one, or Mesa's surfaceless platform). Both libraries are
// opened at run time (dlopen), so symx starts without them. MuJoCo renders
// into its own offscreen framebuffer (mjFB_OFFSCREEN): neither context needs
// a window or a real default framebuffer.
#pragma once

#include <memory>
#include <string>

namespace symx {

enum class GlBackend { kOsMesa, kEgl, kAuto };

// "osmesa", "egl", "auto" (MUJOCO_GL's names); false for anything else
bool ParseGlBackend(const std::string& text, GlBackend* backend);
const char* GlBackendName(GlBackend backend);

// MUJOCO_GL if it is set (osmesa, egl or auto), otherwise OSMesa. Throws
// RenderError for another value (one line naming MUJOCO_GL).
GlBackend GlBackendFromEnvironment();

class GlContext {
 public:
  virtual ~GlContext() = default;
  // makes this context current on the calling thread
  virtual void MakeCurrent() = 0;
  // OSMesa or EGL, and where (for the summary line): "EGL, surfaceless Mesa, llvmpipe (...)"
  virtual std::string Describe() const = 0;
  virtual GlBackend backend() const = 0;
};

// A current context of `backend` (kAuto: EGL, else OSMesa) for width x height
// panels. Throws RenderError, one line naming the package and the step that
// failed. MuJoCo 2.2's GL loader binds its GL functions once per process, to
// the first backend's: asking for the other one later is refused likewise.
std::unique_ptr<GlContext> MakeGlContext(GlBackend backend, int width, int height);

// The two backends (gl_context_osmesa.cc, gl_context_egl.cc); MakeGlContext
// is the way in.
std::unique_ptr<GlContext> MakeOsMesaContext(int width, int height);
std::unique_ptr<GlContext> MakeEglContext();

}  // namespace symx
