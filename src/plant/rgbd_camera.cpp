#include "rgbd_camera.hpp"

#include <cmath>

#include "headless_gl.hpp"
#include "reldyn/core/error.hpp"

namespace reldyn::sim {

using namespace reldyn::experiment;  // the scenario's types

namespace {

vision::CameraIntrinsics pinhole(double fovy_deg, int width, int height) {
  vision::CameraIntrinsics k;
  k.width = width;
  k.height = height;
  k.fy = k.fx = 0.5 * height / std::tan(0.5 * fovy_deg * M_PI / 180.0);
  k.cx = 0.5 * (width - 1);
  k.cy = 0.5 * (height - 1);
  return k;
}

int find_camera(const mjModel* m, const std::string& name) {
  const int id = mj_name2id(m, mjOBJ_CAMERA, name.c_str());
  if (id < 0) throw Error("rgbd camera: no camera '" + name + "' in the model");
  return id;
}

}  // namespace

RgbdCamera::RgbdCamera(const mjModel* model, const RgbdCameraOptions& options)
    : model_(model), options_(options), camera_id_(find_camera(model, options.camera)), rng_(options.seed) {
  check_noise(options.noise);
  const int w = options.width, h = options.height;
  const int off_w = model->vis.global.offwidth, off_h = model->vis.global.offheight;
  if (w <= 0 || h <= 0 || w > off_w || h > off_h)
    throw Error("rgbd camera: resolution " + std::to_string(w) + "x" + std::to_string(h) + " must be positive and fit the model's offscreen buffer " +
                std::to_string(off_w) + "x" + std::to_string(off_h) + " (<visual><global offwidth offheight>)");
  if (!headless_gl_error().empty()) throw Error("rgbd camera: " + headless_gl_error());
  intrinsics_ = pinhole(model->cam_fovy[camera_id_], w, h);
  mjv_defaultScene(&scene_);
  mjv_defaultCamera(&camera_);
  mjv_defaultOption(&option_);
  mjr_defaultContext(&context_);
  for (mjtByte& group : option_.sitegroup) group = 0;  // sites are markers for people, not objects
  for (int group : options.hidden_geom_groups) {
    if (group < 0 || group >= mjNGROUP) throw Error("rgbd camera: geom group " + std::to_string(group) + " is not in 0.." + std::to_string(mjNGROUP - 1));
    option_.geomgroup[group] = 0;
  }
  camera_.type = mjCAMERA_FIXED;
  camera_.fixedcamid = camera_id_;
  mjv_makeScene(model, &scene_, 2000);
  mjr_makeContext(model, &context_, mjFONTSCALE_100);
  rgb_buffer_.resize(3 * static_cast<std::size_t>(w) * h);
  depth_buffer_.resize(static_cast<std::size_t>(w) * h);
}

RgbdCamera::~RgbdCamera() {
  mjr_freeContext(&context_);
  mjv_freeScene(&scene_);
}

Pose RgbdCamera::pose(const mjData* d) const {
  Pose p;
  const Eigen::Map<const Eigen::Matrix<mjtNum, 3, 3, Eigen::RowMajor>> mujoco_axes(d->cam_xmat + 9 * camera_id_);
  p.rotation = mujoco_axes * Vector3(1.0, -1.0, -1.0).asDiagonal();
  p.position = Vector3(d->cam_xpos[3 * camera_id_], d->cam_xpos[3 * camera_id_ + 1], d->cam_xpos[3 * camera_id_ + 2]);
  return p;
}

void RgbdCamera::capture(mjData* d, vision::RgbdFrame& frame) {
  mjv_updateScene(model_, d, &option_, nullptr, &camera_, mjCAT_ALL, &scene_);
  mjr_setBuffer(mjFB_OFFSCREEN, &context_);  // other renderers may have bound their own buffer
  mjr_render(mjrRect{0, 0, options_.width, options_.height}, &scene_, &context_);
  mjr_readPixels(rgb_buffer_.data(), depth_buffer_.data(), mjrRect{0, 0, options_.width, options_.height}, &context_);
  frame.intrinsics = intrinsics_;
  frame.camera_in_world = pose(d);
  read_images(frame);
  add_sensor_noise(options_.noise, rng_, frame);
}

// Flips OpenGL's bottom-up rows and turns the depth buffer into metres along the optical axis:
// the perspective depth buffer holds d = (1/near − 1/z) / (1/near − 1/far), so
// z = near / (1 − d (1 − near/far)); d = 1 (the cleared value) means nothing was hit.
void RgbdCamera::read_images(vision::RgbdFrame& frame) {
  const int w = options_.width, h = options_.height;
  const double near = scene_.camera[0].frustum_near, far = scene_.camera[0].frustum_far;
  frame.rgb.resize(rgb_buffer_.size());
  frame.depth.resize(depth_buffer_.size());
  for (int v = 0; v < h; ++v) {
    const std::size_t src = static_cast<std::size_t>(h - 1 - v) * w, dst = static_cast<std::size_t>(v) * w;
    std::copy(&rgb_buffer_[3 * src], &rgb_buffer_[3 * (src + w)], &frame.rgb[3 * dst]);
    for (int u = 0; u < w; ++u) {
      const double buffer = depth_buffer_[src + u];
      frame.depth[dst + u] = buffer >= 1.0 ? 0.0f : static_cast<float>(near / (1.0 - buffer * (1.0 - near / far)));
    }
  }
}

}  // namespace reldyn::sim
