#include "symx/render/offscreen.h"

#include <mujoco/mujoco.h>

#include <cmath>
#include <cstring>

#include "symx/render/gl_context.h"

namespace symx {
namespace {

constexpr int kMaxGeoms = 2000;  // arm, ghost, trail (one sphere per step)
constexpr float kTrailRgba[4] = {1.0f, 0.45f, 0.0f, 1.0f};
constexpr float kGhostArmRgba[4] = {0.25f, 0.45f, 1.0f, 0.35f};
constexpr float kGhostGoalRgba[4] = {0.1f, 0.75f, 0.95f, 0.45f};

}  // namespace

struct OffscreenRenderer::Impl {
  std::shared_ptr<const Scene> task_scene;
  mjModel* model = nullptr;  // our copy: offscreen size set to the panel's
  mjData* data = nullptr;
  mjData* ghost = nullptr;
  int goal_geom = -1;
  std::unique_ptr<GlContext> context;  // OSMesa or EGL (gl_context.h)
  mjvScene scene;
  mjrContext gl;
  mjvOption option;
  mjvCamera camera;
  mjvGLCamera gl_camera;  // of the last render, for Project
  bool scene_made = false, gl_made = false;
  int width = 0, height = 0;

  ~Impl() {
    if (context != nullptr) context->MakeCurrent();
    if (gl_made) mjr_freeContext(&gl);
    if (scene_made) mjv_freeScene(&scene);
    if (ghost != nullptr) mj_deleteData(ghost);
    if (data != nullptr) mj_deleteData(data);
    if (model != nullptr) mj_deleteModel(model);
    context.reset();  // after MuJoCo's GL objects
  }

};

OffscreenRenderer::OffscreenRenderer(std::shared_ptr<const Scene> scene, int width, int height,
                                     CameraSpec camera, GlBackend backend)
    : impl_(std::make_unique<Impl>()), width_(width), height_(height) {
  Impl& s = *impl_;
  s.task_scene = std::move(scene);
  s.width = width;
  s.height = height;
  s.context = MakeGlContext(backend, width, height);
  s.model = mj_copyModel(nullptr, s.task_scene->model());
  s.model->vis.global.offwidth = width;
  s.model->vis.global.offheight = height;
  s.model->vis.quality.shadowsize = 1024;  // a small shadow map: enough at these sizes
  // the MJCFs' top lights (or none) leave the arms dark from the side: a brighter headlight
  for (int k = 0; k < 3; ++k) {
    s.model->vis.headlight.ambient[k] = 0.35f;
    s.model->vis.headlight.diffuse[k] = 0.6f;
  }
  s.data = mj_makeData(s.model);
  s.ghost = mj_makeData(s.model);
  s.goal_geom = s.task_scene->goal_geom();
  mjv_defaultOption(&s.option);
  mjv_defaultScene(&s.scene);
  mjv_makeScene(s.model, &s.scene, kMaxGeoms);
  s.scene_made = true;
  mjr_defaultContext(&s.gl);
  mjr_makeContext(s.model, &s.gl, mjFONTSCALE_100);
  s.gl_made = true;
  mjr_setBuffer(mjFB_OFFSCREEN, &s.gl);
  if (s.gl.currentBuffer != mjFB_OFFSCREEN || s.gl.offWidth < width || s.gl.offHeight < height) {
    throw RenderError("MuJoCo could not make a " + std::to_string(width) + "x" + std::to_string(height) +
                      " offscreen buffer");
  }
  mjv_defaultCamera(&s.camera);
  s.camera.type = mjCAMERA_FREE;
  s.camera.azimuth = camera.azimuth;
  s.camera.elevation = camera.elevation;
  s.camera.distance = camera.distance;
  for (int k = 0; k < 3; ++k) s.camera.lookat[k] = camera.lookat[k];
}

// cleanup lives in ~Impl, so a constructor that throws half-way frees what it made
OffscreenRenderer::~OffscreenRenderer() = default;

void OffscreenRenderer::Render(const PanelContent& panel, unsigned char* rgb) {
  Impl& s = *impl_;
  s.context->MakeCurrent();
  mjr_setBuffer(mjFB_OFFSCREEN, &s.gl);
  s.task_scene->Pose(panel.state.data(), s.data);
  mjv_updateScene(s.model, s.data, &s.option, nullptr, &s.camera, mjCAT_ALL, &s.scene);
  if (panel.has_ghost) {
    // the transformed state on a second mjData: only moving geoms (arm links, goal), translucent.
    // (Pose runs mj_kinematics with the scene's model; s.model is a copy of it, visual options aside.)
    s.task_scene->Pose(panel.ghost.data(), s.ghost);
    const int before = s.scene.ngeom;
    mjv_addGeoms(s.model, s.ghost, &s.option, nullptr, mjCAT_DYNAMIC, &s.scene);
    for (int i = before; i < s.scene.ngeom; ++i) {
      mjvGeom& g = s.scene.geoms[i];
      const float* rgba = (g.objtype == mjOBJ_GEOM && g.objid == s.goal_geom) ? kGhostGoalRgba : kGhostArmRgba;
      std::memcpy(g.rgba, rgba, sizeof(g.rgba));
      g.segid = -1;
    }
  }
  const double r = s.task_scene->TrailRadius();
  const mjtNum trail_size[3] = {r, r, r};
  for (const auto& p : panel.trail) {
    if (s.scene.ngeom >= s.scene.maxgeom) break;
    const mjtNum pos[3] = {p[0], p[1], p[2]};
    mjvGeom* g = s.scene.geoms + s.scene.ngeom;
    mjv_initGeom(g, mjGEOM_SPHERE, trail_size, pos, nullptr, kTrailRgba);
    g->category = mjCAT_DECOR;
    s.scene.ngeom += 1;
  }
  const mjrRect viewport = {0, 0, width_, height_};
  mjr_render(viewport, &s.scene, &s.gl);
  s.gl_camera = mjv_averageCamera(&s.scene.camera[0], &s.scene.camera[1]);
  if (!panel.caption_titles.empty()) {
    mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, viewport, panel.caption_titles.c_str(),
                panel.caption_values.c_str(), &s.gl);
  }
  // mjr_readPixels gives the bottom row first: flip into image order
  std::vector<unsigned char> bottom_up(static_cast<std::size_t>(width_) * height_ * 3);
  mjr_readPixels(bottom_up.data(), nullptr, viewport, &s.gl);
  const std::size_t row = static_cast<std::size_t>(width_) * 3;
  for (int y = 0; y < height_; ++y) {
    std::memcpy(rgb + y * row, bottom_up.data() + (height_ - 1 - y) * row, row);
  }
}

std::string OffscreenRenderer::Describe() const { return impl_->context->Describe(); }

std::array<double, 2> OffscreenRenderer::Project(const std::array<double, 3>& world) const {
  const mjvGLCamera& c = impl_->gl_camera;
  const double v[3] = {world[0] - c.pos[0], world[1] - c.pos[1], world[2] - c.pos[2]};
  // right = forward x up
  const double right[3] = {c.forward[1] * c.up[2] - c.forward[2] * c.up[1],
                           c.forward[2] * c.up[0] - c.forward[0] * c.up[2],
                           c.forward[0] * c.up[1] - c.forward[1] * c.up[0]};
  const double x = v[0] * right[0] + v[1] * right[1] + v[2] * right[2];
  const double y = v[0] * c.up[0] + v[1] * c.up[1] + v[2] * c.up[2];
  const double z = v[0] * c.forward[0] + v[1] * c.forward[1] + v[2] * c.forward[2];
  const double xn = x * c.frustum_near / z, yn = y * c.frustum_near / z;
  // mjr_render's frustum: half width matched to the viewport's aspect ratio
  const double half_width = 0.5 * width_ / height_ * (c.frustum_top - c.frustum_bottom);
  const double px = (xn - (c.frustum_center - half_width)) / (2 * half_width) * width_;
  const double py_up = (yn - c.frustum_bottom) / (c.frustum_top - c.frustum_bottom) * height_;
  return {px, height_ - py_up};
}

}  // namespace symx
