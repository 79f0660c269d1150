// `symx render CONFIG --model NAME --policy P [--policy Q ...] --episode K -o OUT`
// (docs/render.md): episode K of the config (the goal and start of `symx run`)
// under each policy, side by side, rendered headless with MuJoCo's renderer.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "symx/render/encoder.h"
#include "symx/render/offscreen.h"
#include "symx/runtime/run_config.h"

namespace symx {

struct RenderOptions {
  std::string model;                  // "set/stem", a unique "stem", or a .pt path
  std::vector<std::string> policies;  // one panel each, left to right
  int episode = 0;
  std::string output;                 // .png (film strip), .gif or .mp4
  std::optional<CameraSpec> camera;   // azimuth, elevation, distance; empty: the task's default camera
  int width = 320, height = 240;      // one panel
  int fps = 20;
  int every = 10;                     // film strip: every n-th frame
  bool ghost = false;                 // draw the winning view's state, translucent
  bool progress = true;               // frame counter on stderr when it is a terminal
  std::optional<GlBackend> gl;        // --gl; empty: MUJOCO_GL, else OSMesa (gl_context.h)
};

// "AZ,EL,DIST" (degrees, degrees, metres; the look-at point stays the
// task's) and "WxH"; false if malformed
bool ParseCamera(const std::string& text, std::optional<CameraSpec>* camera);
bool ParseSize(const std::string& text, int* width, int* height);

// The model file NAME names in `config` (see RenderOptions::model); throws ConfigError.
std::string ResolveModel(const RunConfig& config, const std::string& name);

// panels[p][t]: policy p's panel at frame t (one per step and one after the
// last). Throws on bad input (one line: ConfigError, ModelError, RenderError).
// seconds_rendering, if given, gets the time spent in MuJoCo's renderer;
// gl, the GL context's backend and renderer (OffscreenRenderer::Describe).
std::vector<std::vector<Image>> RenderPanels(const RunConfig& config, const RenderOptions& options,
                                             double* seconds_rendering = nullptr, std::string* gl = nullptr);

// What OUT holds: frame t of a video is the policies' panels side by side;
// the .png strip has a row per policy and a column per `every`-th frame (the last included).
std::vector<Image> Compose(const std::vector<std::vector<Image>>& panels, OutputKind kind, int every);

int RenderCommand(const std::string& config_path, const RenderOptions& options);

}  // namespace symx
