#include "reldyn/plant/rgbd_sensor.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "reldyn/core/error.hpp"

namespace reldyn::sim {

using namespace reldyn::experiment;  // the scenario's types

namespace {

using vision::CameraIntrinsics;

// Incidence angle (rad) between each pixel's viewing ray and the surface normal, the normal
// from the ideal depth's neighbours; pi/2 where a neighbour is missing (treated as grazing).
cv::Mat incidence(const cv::Mat& depth, const CameraIntrinsics& k) {
  cv::Mat theta(depth.size(), CV_32F, cv::Scalar(M_PI / 2));
  auto point = [&](int u, int v) { return vision::back_project(k, u, v, depth.at<float>(v, u)); };
  for (int v = 1; v + 1 < depth.rows; ++v)
    for (int u = 1; u + 1 < depth.cols; ++u) {
      if (depth.at<float>(v, u - 1) <= 0 || depth.at<float>(v, u + 1) <= 0 || depth.at<float>(v - 1, u) <= 0 ||
          depth.at<float>(v + 1, u) <= 0)
        continue;
      const Vector3 n = (point(u + 1, v) - point(u - 1, v)).cross(point(u, v + 1) - point(u, v - 1));
      const Vector3 ray = point(u, v);
      theta.at<float>(v, u) = static_cast<float>(std::acos(std::min(1.0, std::abs(n.dot(ray)) / (n.norm() * ray.norm()))));
    }
  return theta;
}

// Pixels within `band` of a depth discontinuity: a relative jump of more than `jump` to a
// 4-neighbour, or a neighbour where nothing was hit (an object's outline against the void).
cv::Mat near_edges(const cv::Mat& depth, double jump, int band) {
  cv::Mat edge(depth.size(), CV_8U, cv::Scalar(0));
  auto step = [&](float a, float b) { return a <= 0 || b <= 0 || std::abs(a - b) > jump * std::min(a, b); };
  for (int v = 0; v < depth.rows; ++v)
    for (int u = 0; u < depth.cols; ++u) {
      const float z = depth.at<float>(v, u);
      if (u + 1 < depth.cols && step(z, depth.at<float>(v, u + 1))) edge.at<std::uint8_t>(v, u) = edge.at<std::uint8_t>(v, u + 1) = 1;
      if (v + 1 < depth.rows && step(z, depth.at<float>(v + 1, u))) edge.at<std::uint8_t>(v, u) = edge.at<std::uint8_t>(v + 1, u) = 1;
    }
  if (band > 0) cv::dilate(edge, edge, cv::getStructuringElement(cv::MORPH_RECT, cv::Size(2 * band + 1, 2 * band + 1)));
  return edge;
}

// Unit-variance Gaussian noise, correlated over `px` pixels (Gaussian kernel): blurring scales
// the variance by (sum of squared kernel weights)^2, which the gain undoes.
cv::Mat correlated_noise(cv::Size size, double px, std::mt19937_64& rng) {
  cv::Mat n(size, CV_32F);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  for (auto it = n.begin<float>(); it != n.end<float>(); ++it) *it = normal(rng);
  if (px <= 0.0) return n;
  const int ksize = 2 * static_cast<int>(std::ceil(3.0 * px)) + 1;
  const cv::Mat kernel = cv::getGaussianKernel(ksize, px, CV_64F);
  cv::sepFilter2D(n, n, CV_32F, kernel, kernel, cv::Point(-1, -1), 0.0, cv::BORDER_REFLECT);
  return n / kernel.dot(kernel);
}

void add_colour_noise(double sigma, std::mt19937_64& rng, std::vector<std::uint8_t>& rgb) {
  if (sigma <= 0.0) return;
  std::normal_distribution<double> normal(0.0, sigma);
  for (std::uint8_t& c : rgb) c = cv::saturate_cast<std::uint8_t>(c + normal(rng));
}

}  // namespace

void add_sensor_noise(const StructuredLightNoise& n, std::mt19937_64& rng, vision::RgbdFrame& f) {
  if (!n.enabled) return;
  check_noise(n);
  vision::check_frame(f);
  const CameraIntrinsics& k = f.intrinsics;
  cv::Mat depth(k.height, k.width, CV_32F, f.depth.data());
  const cv::Mat ideal = depth.clone();
  const cv::Mat theta = incidence(ideal, k);
  const cv::Mat edge = near_edges(ideal, n.edge_jump, n.edge_band_px);
  const cv::Mat noise = correlated_noise(depth.size(), n.correlation_px, rng);
  const float max_theta = static_cast<float>(n.max_incidence_deg * M_PI / 180.0);
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) {
      const float z = ideal.at<float>(v, u), t = theta.at<float>(v, u);
      float& out = depth.at<float>(v, u);
      if (z < n.min_range || z > n.max_range || t > max_theta || edge.at<std::uint8_t>(v, u)) {
        out = 0.0f;
        continue;
      }
      double measured = z + n.sigma_z(z, t) * noise.at<float>(v, u);
      if (n.disparity_step > 0.0) measured = 1.0 / (n.disparity_step * std::round(1.0 / (n.disparity_step * measured)));
      out = static_cast<float>(measured);
    }
  add_colour_noise(n.colour_sigma, rng, f.rgb);
}

}  // namespace reldyn::sim
