#include "reldyn/vision/foam_spots.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "reldyn/core/error.hpp"

namespace reldyn::vision {

namespace {

std::string pixel_text(const Eigen::Vector2d& p) {
  char b[64];
  std::snprintf(b, sizeof(b), "pixel (%.0f, %.0f)", p.x(), p.y());
  return b;
}

std::string point_text(const Vector3& p) {
  char b[96];
  std::snprintf(b, sizeof(b), "(%.3f, %.3f, %.3f) m", p.x(), p.y(), p.z());
  return b;
}

cv::Mat disc(int diameter_px) {
  return cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(diameter_px, diameter_px));
}

// Foam is bright and unsaturated; opening drops isolated bright pixels (highlights, noise),
// closing joins the lumps of one irregular blob.
cv::Mat foam_mask(const RgbdFrame& f, const FoamSpotConfig& c) {
  const CameraIntrinsics& k = f.intrinsics;
  const cv::Mat rgb(k.height, k.width, CV_8UC3, const_cast<std::uint8_t*>(f.rgb.data()));
  cv::Mat hsv, mask;
  cv::cvtColor(rgb, hsv, cv::COLOR_RGB2HSV);
  cv::inRange(hsv, cv::Scalar(0, 0, c.min_value), cv::Scalar(180, c.max_saturation, 255), mask);
  cv::morphologyEx(mask, mask, cv::MORPH_OPEN, disc(c.open_px));
  cv::morphologyEx(mask, mask, cv::MORPH_CLOSE, disc(c.close_px));
  return mask;
}

// Component-wise median: robust to depth dropouts, edge outliers and the odd background pixel.
Vector3 median(std::vector<Vector3>& points) {
  Vector3 m;
  const auto mid = points.begin() + static_cast<std::ptrdiff_t>(points.size() / 2);
  for (int i = 0; i < 3; ++i) {
    std::nth_element(points.begin(), mid, points.end(), [i](const Vector3& a, const Vector3& b) { return a(i) < b(i); });
    m(i) = (*mid)(i);
  }
  return m;
}

// The blob's silhouette centroid sees its centre (exactly for an ellipsoid, closely for a cluster
// of lumps), and a dome of foam has its centre at about half its median visible height above
// the surface it lies on: cut the centroid's ray at that height, then drop onto the support.
// (The median surface point itself leans towards the camera by 5-9 mm at 45 deg viewing.)
std::optional<Vector3> spot_on_support(const RgbdFrame& f, const FoamBlob& b, const Plane& support) {
  const Vector3 n = support.normal.normalized();
  const Vector3 origin = f.camera_in_world.position;
  const Vector3 ray = f.camera_in_world.rotation * back_project(f.intrinsics, b.centroid_px.x(), b.centroid_px.y(), 1.0).normalized();
  if (std::abs(ray.dot(n)) < 0.1) return std::nullopt;  // support seen edge-on (within 6 deg)
  const double t = (0.5 * b.height - (origin - support.point).dot(n)) / ray.dot(n);
  const Vector3 centre = origin + t * ray;
  return centre - (centre - support.point).dot(n) * n;
}

// The camera-frame points of the blob's inner pixels (eroded by the margin: border pixels mix
// foam and background) that have depth; `inner_px` counts the inner pixels.
std::vector<Vector3> inner_points(const RgbdFrame& f, const cv::Mat& blob_mask, const cv::Rect& roi, int margin, int& inner_px) {
  cv::Mat inner;
  cv::erode(blob_mask, inner, disc(2 * margin + 1), cv::Point(-1, -1), 1, cv::BORDER_CONSTANT, 0);
  inner_px = cv::countNonZero(inner);
  std::vector<Vector3> points;
  for (int y = 0; y < inner.rows; ++y)
    for (int x = 0; x < inner.cols; ++x) {
      const float z = f.depth_at(roi.x + x, roi.y + y);
      if (inner.at<std::uint8_t>(y, x) && z > 0.0f) points.push_back(back_project(f.intrinsics, roi.x + x, roi.y + y, z));
    }
  return points;
}

// Fraction of the ring around the blob (with depth) that is nearer than the foam by more than
// occlusion_depth: something in front of the marker that may hide part of it.
double occluded_fraction(const RgbdFrame& f, const cv::Mat& blob_mask, const cv::Rect& roi, double foam_z, const FoamSpotConfig& c) {
  cv::Mat ring;
  cv::dilate(blob_mask, ring, disc(2 * c.occlusion_ring_px + 1));
  ring &= ~blob_mask;
  int with_depth = 0, nearer = 0;
  for (int y = 0; y < ring.rows; ++y)
    for (int x = 0; x < ring.cols; ++x) {
      const float z = f.depth_at(roi.x + x, roi.y + y);
      if (!ring.at<std::uint8_t>(y, x) || z <= 0.0f) continue;
      ++with_depth;
      if (z < foam_z - c.occlusion_depth) ++nearer;
    }
  return with_depth ? static_cast<double>(nearer) / with_depth : 0.0;
}

// Fills the blob's 3D fields from the depth image, or its rejection.
void measure_depth(const RgbdFrame& f, const cv::Mat& blob_mask, const cv::Rect& roi, const FoamSpotConfig& c, FoamBlob& b) {
  int inner_px = 0;
  std::vector<Vector3> points = inner_points(f, blob_mask, roi, c.depth_margin_px, inner_px);
  b.valid_depth_px = static_cast<int>(points.size());
  const Vector3 p_c = points.empty() ? Vector3::Zero() : median(points);
  const double hidden = points.empty() ? 0.0 : occluded_fraction(f, blob_mask, roi, p_c.z(), c);
  if (hidden > c.max_occluded_fraction) {  // the most specific reason first: it also explains sparse depth
    b.rejection = "blob at " + pixel_text(b.centroid_px) + " is partly occluded (something nearer surrounds " +
                  std::to_string(static_cast<int>(std::lround(100 * hidden))) + " % of it)";
    return;
  }
  if (b.valid_depth_px < c.min_valid_depth_px || b.valid_depth_px < c.min_valid_depth_fraction * inner_px) {
    b.rejection = "blob at " + pixel_text(b.centroid_px) + " has depth at " + std::to_string(b.valid_depth_px) + " of " +
                  std::to_string(inner_px) + " inner pixels (occluded, out of the sensor's range or not a marker)";
    return;
  }
  b.diameter = 2.0 * std::sqrt(b.area_px / M_PI) * p_c.z() / (0.5 * (f.intrinsics.fx + f.intrinsics.fy));
  b.surface_point = camera_to_world(f.camera_in_world, p_c);
  b.spot = b.surface_point;
  if (!c.support) return;
  b.height = (b.surface_point - c.support->point).dot(c.support->normal.normalized());
  const std::optional<Vector3> spot = spot_on_support(f, b, *c.support);
  if (spot) b.spot = *spot;
  else b.rejection = "blob at " + pixel_text(b.centroid_px) + " lies on a support plane the camera sees edge-on";
}

// Why a measured blob cannot be a marker, or "".
std::string implausibility(const FoamBlob& b, const FoamSpotConfig& c) {
  char range[64];
  if (b.diameter < c.min_diameter || b.diameter > c.max_diameter) {
    std::snprintf(range, sizeof(range), "%.0f mm across, expected %.0f-%.0f mm", 1e3 * b.diameter, 1e3 * c.min_diameter,
                  1e3 * c.max_diameter);
    return "blob at " + pixel_text(b.centroid_px) + " is " + range +
           (b.diameter < c.min_diameter ? " (partly occluded, or not a marker)" : " (not a marker)");
  }
  if (c.support && (b.height < c.min_height || b.height > c.max_height)) {
    std::snprintf(range, sizeof(range), "%.0f mm, expected %.0f to %.0f mm", 1e3 * b.height, 1e3 * c.min_height, 1e3 * c.max_height);
    return "blob at " + pixel_text(b.centroid_px) + " stands " + range + " above the support surface (" +
           (b.height > c.max_height ? "something nearer hides it, or it is not on the chain)" : "it is not on the chain)");
  }
  const bool inside = (b.spot.array() >= c.workspace_min.array()).all() && (b.spot.array() <= c.workspace_max.array()).all();
  if (!inside)
    return "blob at " + pixel_text(b.centroid_px) + " is at " + point_text(b.spot) + ", outside the workspace box " +
           point_text(c.workspace_min) + " to " + point_text(c.workspace_max);
  return "";
}

FoamBlob measure_blob(const RgbdFrame& f, const cv::Mat& labels, const cv::Mat& stats, const cv::Mat& centroids, int label,
                      const FoamSpotConfig& c) {
  FoamBlob b;
  b.area_px = stats.at<int>(label, cv::CC_STAT_AREA);
  b.bbox_x = stats.at<int>(label, cv::CC_STAT_LEFT);
  b.bbox_y = stats.at<int>(label, cv::CC_STAT_TOP);
  b.bbox_width = stats.at<int>(label, cv::CC_STAT_WIDTH);
  b.bbox_height = stats.at<int>(label, cv::CC_STAT_HEIGHT);
  b.centroid_px = Eigen::Vector2d(centroids.at<double>(label, 0), centroids.at<double>(label, 1));
  const cv::Rect bbox(b.bbox_x, b.bbox_y, b.bbox_width, b.bbox_height);
  if (bbox.x == 0 || bbox.y == 0 || bbox.x + bbox.width == labels.cols || bbox.y + bbox.height == labels.rows) {
    b.rejection = "blob at " + pixel_text(b.centroid_px) + " touches the image border (marker partly out of view)";
    return b;
  }
  const int pad = std::max(c.depth_margin_px, c.occlusion_ring_px) + 1;  // room for the ring around the blob
  const cv::Rect roi = (bbox + cv::Size(2 * pad, 2 * pad) - cv::Point(pad, pad)) & cv::Rect(0, 0, labels.cols, labels.rows);
  measure_depth(f, labels(roi) == label, roi, c, b);
  if (b.rejection.empty()) b.rejection = implausibility(b, c);
  return b;
}

// The labelling rule (see the header), once every blob is plausible; else the first reason it fails.
void label_spots(const FoamSpotConfig& c, FoamSpots& s) {
  for (const FoamBlob& b : s.blobs)
    if (!b.rejection.empty()) {
      s.error = "foam markers: " + b.rejection;
      return;
    }
  const std::size_t n = s.blobs.size();
  if (n != 2) {
    s.error = n == 0 ? "foam markers: none in view (expected a gripping and a cleaning marker)"
                     : "foam markers: found " + std::to_string(n) + ", expected 2 (" +
                           (n < 2 ? "a marker is out of view or occluded)" : "ambiguous: another white object in view?)");
    return;
  }
  const Vector3 axis = c.grip_to_clean.normalized();
  const double along[2] = {s.blobs[0].spot.dot(axis), s.blobs[1].spot.dot(axis)};
  if (std::abs(along[1] - along[0]) < c.min_separation) {
    char b[160];
    std::snprintf(b, sizeof(b), "foam markers: the two markers are %.0f mm apart along grip_to_clean, need %.0f mm to tell them apart",
                  1e3 * std::abs(along[1] - along[0]), 1e3 * c.min_separation);
    s.error = b;
    return;
  }
  s.grip_blob = along[0] < along[1] ? 0 : 1;
  s.clean_blob = 1 - s.grip_blob;
  s.grip = s.blobs[s.grip_blob].spot;
  s.clean = s.blobs[s.clean_blob].spot;
}

}  // namespace

FoamSpots find_foam_spots(const RgbdFrame& frame, const FoamSpotConfig& config) {
  check_frame(frame);
  check_config(config);
  cv::Mat labels, stats, centroids;
  const int n = cv::connectedComponentsWithStats(foam_mask(frame, config), labels, stats, centroids, 8, CV_32S);
  FoamSpots spots;
  for (int label = 1; label < n; ++label)  // 0 is the background
    if (stats.at<int>(label, cv::CC_STAT_AREA) >= config.speckle_px)
      spots.blobs.push_back(measure_blob(frame, labels, stats, centroids, label, config));
  label_spots(config, spots);
  return spots;
}

}  // namespace reldyn::vision
