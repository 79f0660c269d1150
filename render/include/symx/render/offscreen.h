// Headless rendering of the WidowX scene with MuJoCo 2.2's own renderer
// (mjv_updateScene, mjr_render, mjr_readPixels) into an OSMesa context.
// libOSMesa is opened at run time (dlopen), so symx runs without it and
// `symx render` says which package is missing. MuJoCo headers stay in the .cc.
#pragma once

#include <array>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "symx/envs/widowx_reach.h"

namespace symx {

class RenderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct CameraSpec {
  double azimuth = 200.0;   // degrees (180: looking along -x, at the arm's front)
  double elevation = -35.0; // degrees (negative: looking down)
  double distance = 0.8;    // m from the look-at point
  std::array<double, 3> lookat = {0.05, 0.0, 0.2};
};

// Joint angles and goal: what the scene shows of one environment state.
struct ArmPose {
  std::array<double, kNumJoints> q{};
  std::array<double, 3> goal{};
};

// One panel: the arm, the goal, the end effector's trail so far, optionally
// the translucent ghost (the view the critic preferred) and a caption
// (mjr_overlay's two columns: titles and values, lines split by '\n').
struct PanelContent {
  ArmPose arm;
  std::vector<std::array<double, 3>> trail;
  bool has_ghost = false;
  ArmPose ghost;
  std::string caption_titles, caption_values;
};

class OffscreenRenderer {
 public:
  // Makes the OSMesa context and MuJoCo's scene and offscreen buffer for
  // width x height panels. Throws RenderError (one line, naming the package
  // if libOSMesa is missing).
  OffscreenRenderer(std::shared_ptr<const WidowXModel> model, int width, int height, CameraSpec camera);
  ~OffscreenRenderer();
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;

  int width() const { return width_; }
  int height() const { return height_; }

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
