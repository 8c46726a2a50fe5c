#include "reldyn/plant/camera.hpp"

#include "plant_impl.hpp"
#include "rgbd_camera.hpp"

namespace reldyn::sim {

PlantCamera::PlantCamera(const Plant& plant, const RgbdCameraOptions& options)
    : camera_(std::make_unique<RgbdCamera>(PlantAccess::of(plant).model, options)) {}

PlantCamera::~PlantCamera() = default;

const vision::CameraIntrinsics& PlantCamera::intrinsics() const { return camera_->intrinsics(); }

void PlantCamera::capture(const Plant& plant, vision::RgbdFrame& frame) { camera_->capture(PlantAccess::of(plant).data, frame); }

}  // namespace reldyn::sim
