#include "symx/render/render_command.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>

#include "symx/render/caption.h"
#include "symx/render/episode.h"
#include "symx/render/film_strip.h"
#include "symx/render/scene.h"
#include "symx/runtime/model.h"
#include "symx/runtime/symmetry_set.h"
#include "symx/common/text_util.h"

namespace symx {
namespace fs = std::filesystem;

namespace {

bool ParseDoubles(const std::string& text, char separator, std::vector<double>* out) {
  std::stringstream in(text);
  std::string part;
  out->clear();
  while (std::getline(in, part, separator)) {
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(part, &used);
    } catch (const std::exception&) {
      return false;
    }
    if (used != part.size() || !std::isfinite(v)) return false;
    out->push_back(v);
  }
  return !text.empty() && text.back() != separator;
}

const PolicyConfig& FindPolicy(const RunConfig& config, const std::string& name) {
  for (const auto& p : config.policies) {
    if (p.name == name) return p;
  }
  std::vector<std::string> names;
  for (const auto& p : config.policies) names.push_back(p.name);
  throw ConfigError(config.file + ": --policy " + name + ": no such policy (have: " + JoinNames(names) + ")");
}

}  // namespace

bool ParseCamera(const std::string& text, std::optional<CameraSpec>* camera) {
  std::vector<double> v;
  if (!ParseDoubles(text, ',', &v) || v.size() != 3 || v[2] <= 0 || v[2] > 100) return false;
  CameraSpec spec;
  spec.azimuth = v[0];
  spec.elevation = v[1];
  spec.distance = v[2];
  *camera = spec;
  return true;
}

bool ParseSize(const std::string& text, int* width, int* height) {
  const std::size_t x = text.find('x');
  if (x == std::string::npos) return false;
  int wh[2];
  const std::string parts[2] = {text.substr(0, x), text.substr(x + 1)};
  for (int i = 0; i < 2; ++i) {
    if (parts[i].empty() || parts[i].size() > 5 ||
        parts[i].find_first_not_of("0123456789") != std::string::npos) {
      return false;
    }
    wh[i] = std::stoi(parts[i]);
    if (wh[i] < 16 || wh[i] > 4096) return false;
  }
  *width = wh[0];
  *height = wh[1];
  return true;
}

std::string ResolveModel(const RunConfig& config, const std::string& name) {
  std::vector<std::string> matches, examples;
  for (const auto& set : config.model_sets) {
    for (const auto& file : set.files) {
      const std::string stem = fs::path(file).stem().string();
      if (examples.size() < 3) examples.push_back(set.name + "/" + stem);
      if (name == set.name + "/" + stem || name == stem) matches.push_back(file);
    }
  }
  if (matches.size() == 1) return matches[0];
  if (matches.size() > 1) {
    throw ConfigError(config.file + ": --model " + name + ": several model sets have it; name it as SET/" + name);
  }
  if (fs::path(name).extension() == ".pt" && fs::is_regular_file(name)) return name;
  throw ConfigError(config.file + ": --model " + name + ": no such model in the config's model sets (expected SET/NAME, e.g. " +
                    JoinNames(examples) + ", or a .pt file)");
}

std::vector<std::vector<Image>> RenderPanels(const RunConfig& config, const RenderOptions& options,
                                             double* seconds_rendering, std::string* gl) {
  const GlBackend backend = options.gl ? *options.gl : GlBackendFromEnvironment();
  if (options.policies.empty()) throw ConfigError(config.file + ": --policy: name at least one policy");
  if (options.episode < 0 || options.episode >= config.env.episodes) {
    throw ConfigError(config.file + ": --episode " + std::to_string(options.episode) + ": expected 0.." +
                      std::to_string(config.env.episodes - 1) + " (env.episodes is " +
                      std::to_string(config.env.episodes) + ")");
  }
  std::vector<const PolicyConfig*> policies;
  for (const auto& name : options.policies) policies.push_back(&FindPolicy(config, name));
  // the scene first: a task without one is refused before anything is loaded
  const std::shared_ptr<const Scene> scene = SceneFor(*config.env.task);
  const TaskSpec& spec = config.env.task->spec();
  const std::string model_file = ResolveModel(config, options.model);
  Numerics numerics = Numerics::kExact;
  ParseNumerics(config.numerics, &numerics);  // checked when read: the episode symx run would have run
  const auto model =
      ActorCriticModel::Load(model_file, spec.obs_dim, spec.act_dim, spec.name, ModelEngine::kAuto, numerics);
  const SymmetrySet symmetries = SymmetrySet::Load(config, spec.obs_dim, spec.act_dim);

  CameraSpec camera = scene->DefaultCamera();
  if (options.camera) {
    camera.azimuth = options.camera->azimuth;
    camera.elevation = options.camera->elevation;
    camera.distance = options.camera->distance;
  }
  // before the episodes: a missing or failing GL backend is reported at once
  OffscreenRenderer renderer(scene, options.width, options.height, camera, backend);
  if (gl != nullptr) *gl = renderer.Describe();

  std::vector<RecordedEpisode> episodes;
  for (const PolicyConfig* p : policies) {
    SymmetryPolicy policy(symmetries.CandidatesOf(*p), p->mode, spec.obs_dim, spec.act_dim, spec.action_low,
                          spec.action_high);
    policy.set_name(p->name);
    episodes.push_back(RecordEpisode(*model, policy, config.env, options.episode, *scene));
  }
  const bool show = options.progress && ::isatty(STDERR_FILENO);
  // an episode that ended early (a terminal state) holds its last frame
  int frames = 0;
  for (const auto& e : episodes) frames = std::max(frames, static_cast<int>(e.frames.size()));
  std::vector<std::vector<Image>> panels(episodes.size());
  double seconds = 0;
  for (std::size_t p = 0; p < episodes.size(); ++p) {
    const int own = static_cast<int>(episodes[p].frames.size());
    for (int t = 0; t < frames; ++t) {
      if (t >= own) {
        panels[p].push_back(panels[p].back());
        continue;
      }
      Image image;
      image.width = options.width;
      image.height = options.height;
      image.rgb.resize(static_cast<std::size_t>(options.width) * options.height * 3);
      const auto start = std::chrono::steady_clock::now();
      renderer.Render(PanelOf(episodes[p], t, options.ghost), image.rgb.data());
      seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      panels[p].push_back(std::move(image));
      if (show) std::fprintf(stderr, "\r  rendering %s: frame %d/%d   ", episodes[p].policy.c_str(), t + 1, frames);
    }
  }
  if (show) std::fprintf(stderr, "\r%60s\r", "");
  if (seconds_rendering != nullptr) *seconds_rendering = seconds;
  return panels;
}

std::vector<Image> Compose(const std::vector<std::vector<Image>>& panels, OutputKind kind, int every) {
  std::vector<Image> out;
  if (panels.empty() || panels[0].empty()) return out;
  const int frames = static_cast<int>(panels[0].size());
  if (kind == OutputKind::kPng) {
    std::vector<int> columns;
    for (int t = 0; t < frames; t += std::max(every, 1)) columns.push_back(t);
    if (columns.back() != frames - 1) columns.push_back(frames - 1);
    std::vector<std::vector<const Image*>> rows;
    for (const auto& policy : panels) {
      rows.emplace_back();
      for (int t : columns) rows.back().push_back(&policy[t]);
    }
    out.push_back(Grid(rows));
    return out;
  }
  for (int t = 0; t < frames; ++t) {
    std::vector<const Image*> row;
    for (const auto& policy : panels) row.push_back(&policy[t]);
    out.push_back(SideBySide(row));
  }
  return out;
}

int RenderCommand(const std::string& config_path, const RenderOptions& options) {
  try {
    const OutputKind kind = OutputKindOf(options.output);
    const fs::path parent = fs::absolute(options.output).parent_path();
    if (!fs::is_directory(parent)) {
      throw RenderError(options.output + ": the folder " + parent.string() + " does not exist");
    }
    if (FfmpegPath().empty()) {
      throw RenderError(options.output + ": writing .png/.gif/.mp4 needs ffmpeg, which is not installed (apt-get install ffmpeg)");
    }
    const RunConfig config = LoadRunConfig(config_path);
    UseSingleThreadedTorch();
    double seconds = 0;
    const auto start = std::chrono::steady_clock::now();
    std::string gl;
    const auto panels = RenderPanels(config, options, &seconds, &gl);
    const std::vector<Image> frames = Compose(panels, kind, options.every);
    EncodeFrames(frames, kind, options.fps, options.output);
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const std::size_t rendered = panels.size() * panels[0].size();
    std::printf("symx render: %zu policies x %zu frames at %dx%d, %.1f ms per frame in MuJoCo's renderer (%s), %.2f s in all; wrote %s\n",
                panels.size(), panels[0].size(), options.width, options.height, 1000.0 * seconds / rendered,
                gl.c_str(), total, options.output.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "symx render: %s\n", OneLine(e.what()).c_str());
    return 1;
  }
}

}  // namespace symx
