#include "reldyn/experiment/foam_marker.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <random>

#include "reldyn/core/error.hpp"

namespace reldyn::experiment {

namespace {

void check(const FoamMarkerOptions& o) {
  auto range = [](double lo, double hi, const char* what) {
    if (!(std::isfinite(lo) && std::isfinite(hi) && lo > 0.0 && hi >= lo))
      throw Error(std::string("foam marker: need 0 < min_") + what + " <= max_" + what);
  };
  if (o.min_lumps < 1 || o.max_lumps < o.min_lumps) throw Error("foam marker: need 1 <= min_lumps <= max_lumps");
  range(o.min_lump_radius, o.max_lump_radius, "lump_radius");
  range(o.min_lump_height, o.max_lump_height, "lump_height");
  if (!(o.spread_x >= 0.0 && o.spread_y >= 0.0)) throw Error("foam marker: spread_x and spread_y must be >= 0");
  if (!(o.sink >= 0.0 && o.sink < 1.0)) throw Error("foam marker: sink must be in [0, 1)");
}

}  // namespace

FoamMarker random_foam_marker(const FoamMarkerOptions& o, std::uint64_t seed) {
  check(o);
  std::mt19937_64 rng(seed);
  auto uniform = [&rng](double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng); };
  FoamMarker marker;
  const int n = std::uniform_int_distribution<int>(o.min_lumps, o.max_lumps)(rng);
  Eigen::Vector2d weighted_centre = Eigen::Vector2d::Zero();
  double total_area = 0.0;
  for (int i = 0; i < n; ++i) {
    FoamLump lump;
    lump.semi_axes = Vector3(uniform(o.min_lump_radius, o.max_lump_radius), uniform(o.min_lump_radius, o.max_lump_radius),
                             uniform(o.min_lump_height, o.max_lump_height));
    lump.centre = Vector3(uniform(-o.spread_x, o.spread_x), uniform(-o.spread_y, o.spread_y), (1.0 - 2.0 * o.sink) * lump.semi_axes.z());
    lump.yaw = uniform(0.0, M_PI);
    const double area = lump.semi_axes.x() * lump.semi_axes.y();
    weighted_centre += area * lump.centre.head<2>();
    total_area += area;
    marker.lumps.push_back(lump);
  }
  for (FoamLump& lump : marker.lumps) lump.centre.head<2>() -= weighted_centre / total_area;
  return marker;
}

}  // namespace reldyn::experiment
