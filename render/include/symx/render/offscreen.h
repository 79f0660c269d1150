// Headless rendering of a task's scene (scene.h) with MuJoCo 2.2's own
// renderer (mjv_updateScene, mjr_render, mjr_readPixels) in an OSMesa or EGL
// context (gl_context.h). Both libraries are opened at run time (dlopen), so
// symx runs without them and `symx render` says which package is missing.
// MuJoCo headers stay in the .cc.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "symx/render/gl_context.h"
#include "symx/render/scene.h"

namespace symx {

// One panel: the task's state (its state vector), the end effector's trail
// so far, optionally the translucent ghost (the state of the view the critic
// preferred) and a caption (mjr_overlay's two columns: titles and values,
// lines split by '\n').
struct PanelContent {
  std::vector<double> state;
  std::vector<std::array<double, 3>> trail;
  bool has_ghost = false;
  std::vector<double> ghost;
  std::string caption_titles, caption_values;
};

class OffscreenRenderer {
 public:
  // Makes the GL context (`backend`) and MuJoCo's scene and offscreen buffer
  // for width x height panels of `scene`. Throws RenderError (one line,
  // naming the package if the backend's library is missing or fails).
  OffscreenRenderer(std::shared_ptr<const Scene> scene, int width, int height, CameraSpec camera,
                    GlBackend backend = GlBackend::kOsMesa);
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  int width() const { return width_; }
  int height() const { return height_; }
  // the context's backend and renderer: "OSMesa, llvmpipe (LLVM 15.0.6, 256 bits)"
  std::string Describe() const;

  // Renders one panel into rgb (width x height x 3, top row first).
  void Render(const PanelContent& panel, unsigned char* rgb);

  // Where a world point lands in the last rendered panel: pixel x from the
  // left, y from the top (the pinhole model of mjr_render's glFrustum).
  std::array<double, 2> Project(const std::array<double, 3>& world) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int width_, height_;
};

}  // namespace symx
