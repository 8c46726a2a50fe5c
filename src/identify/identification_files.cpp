#include "reldyn/identify/identification_files.hpp"

#include <yaml-cpp/yaml.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "reldyn/core/error.hpp"

namespace reldyn::identify {

namespace {

using nlohmann::json;

json list(const VectorX& v) {
  json out = json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back(std::isfinite(v(i)) ? json(v(i)) : json(nullptr));
  return out;
}

json estimate_json(const Estimate& e, double factor = 1.0) {
  return {{"value", list(factor * e.value)}, {"std_error", list(factor * e.std_error)}};
}

// The fitted samples for the plots, every kPlotEvery-th (the fit's own rate is 200 Hz).
constexpr Eigen::Index kPlotEvery = 4;

json rows_json(const MatrixX& m) {
  json rows = json::array();
  for (Eigen::Index r = 0; r < m.rows(); r += kPlotEvery) rows.push_back(list(m.row(r).transpose()));
  return rows;
}

json every_json(const VectorX& v) {
  json out = json::array();
  for (Eigen::Index r = 0; r < v.size(); r += kPlotEvery) out.push_back(v(r));
  return out;
}

json arm_json(const ArmSetup& arm, const ArmEstimate& e) {
  const double k = armature_factor(arm);
  json payload = {{"mass_kg", {{"value", e.mass.value(0)}, {"std_error", e.mass.std_error(0)}}},
                  {"com_m", estimate_json(e.com)},
                  {"inertia_origin_kgm2", estimate_json(e.inertia_origin)},
                  {"found", payload_found(e)}};
  const bool split = friction_separated(e);
  json out = {{"armature", estimate_json(e.armature, k)},
          {"apparent_armature", estimate_json(e.armature)},
          {"torque_loop_gain", k - 1.0},
          {"friction_separated", split},
          {"viscous", estimate_json(split ? e.link_viscous : e.viscous)},
          {"coulomb", estimate_json(split ? e.link_coulomb : e.coulomb)},
          {"commanded_viscous", estimate_json(e.viscous)},
          {"commanded_coulomb", estimate_json(e.coulomb)},
          {"torque_lag_s", estimate_json(e.lag)},
          {"payload", payload},
          {"residual_rms_Nm", list(e.residual_rms)},
          {"torque_rms_Nm", list(e.torque_rms)},
          {"rows", e.rows},
          {"samples", {{"time_s", every_json(e.time)}, {"measured_Nm", rows_json(e.measured)}, {"predicted_Nm", rows_json(e.predicted)}}}};
  if (split) {
    out["motor_viscous"] = estimate_json(motor_friction(e.viscous, e.link_viscous, k));
    out["motor_coulomb"] = estimate_json(motor_friction(e.coulomb, e.link_coulomb, k));
  }
  return out;
}

// Six significant digits (the estimates' standard errors are far above the seventh), as the
// scalar's text: yaml-cpp would print a double's every digit.
std::string rounded(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", v);
  return text;
}

YAML::Node flow_list(const VectorX& v) {
  YAML::Node n(YAML::NodeType::Sequence);
  for (Eigen::Index i = 0; i < v.size(); ++i) n.push_back(rounded(v(i)));
  n.SetStyle(YAML::EmitterStyle::Flow);
  return n;
}

// The payload's inertia about its COM from the one about the tip origin: I_C = I_O − m (|c|² I − c cᵀ).
VectorX inertia_about_com(const ArmEstimate& e) {
  const VectorX& o = e.inertia_origin.value;
  Matrix3 I;
  I << o(0), o(1), o(2), o(1), o(3), o(4), o(2), o(4), o(5);
  const Vector3 c = e.com.value;
  I -= e.mass.value(0) * (c.squaredNorm() * Matrix3::Identity() - c * c.transpose());
  VectorX out(6);
  out << I(0, 0), I(0, 1), I(0, 2), I(1, 1), I(1, 2), I(2, 2);
  return out;
}

void write_arm(YAML::Node arm, const ArmSetup& setup, const ArmEstimate& e) {
  arm["urdf"] = std::filesystem::absolute(setup.urdf).lexically_normal().string();
  YAML::Node drive = arm["drive"];
  drive["armature"] = flow_list(armature_factor(setup) * e.armature.value.cwiseMax(0.0));
  if (friction_separated(e)) {
    const double k = armature_factor(setup);
    drive["viscous"] = flow_list(e.link_viscous.value.cwiseMax(0.0));
    drive["coulomb"] = flow_list(e.link_coulomb.value.cwiseMax(0.0));
    drive["motor_viscous"] = flow_list(motor_friction(e.viscous, e.link_viscous, k).value);
    drive["motor_coulomb"] = flow_list(motor_friction(e.coulomb, e.link_coulomb, k).value);
  } else {
    drive["viscous"] = flow_list(e.viscous.value.cwiseMax(0.0));
    drive["coulomb"] = flow_list(e.coulomb.value.cwiseMax(0.0));
  }
  drive.SetStyle(YAML::EmitterStyle::Flow);
  if (!payload_found(e)) {
    arm.remove("payload");
    return;
  }
  YAML::Node payload(YAML::NodeType::Map);
  payload["mass"] = rounded(e.mass.value(0));
  payload["com"] = flow_list(e.com.value);
  // A rotational inertia that is not positive semi-definite (poorly excited) is left out.
  const VectorX i = inertia_about_com(e);
  Matrix3 I;
  I << i(0), i(1), i(2), i(1), i(3), i(4), i(2), i(4), i(5);
  if (Eigen::SelfAdjointEigenSolver<Matrix3>(I).eigenvalues().minCoeff() >= 0.0) payload["inertia"] = flow_list(i);
  payload.SetStyle(YAML::EmitterStyle::Flow);
  arm["payload"] = payload;
}

}  // namespace

double armature_factor(const ArmSetup& arm) {
  return arm.drive.elastic() && arm.drive.torque_loop.rate_hz > 0 ? 1.0 + arm.drive.torque_loop.gain : 1.0;
}

VectorX prior_armature_floor(const ArmSetup& arm, double share) {
  if (!arm.has_drive) return VectorX();
  return share * arm.drive.apparent_armature();
}

bool friction_separated(const ArmEstimate& e) {
  return e.link_viscous.value.size() == e.viscous.value.size() && e.link_coulomb.value.size() == e.coulomb.value.size() &&
         e.link_viscous.value.size() > 0;
}

Estimate motor_friction(const Estimate& total, const Estimate& link, double torque_loop_factor) {
  if (total.value.size() != link.value.size() || total.std_error.size() != link.std_error.size()) {
    throw Error("motor-side friction: the total and the link side have different joint counts");
  }
  Estimate m;
  m.value = (torque_loop_factor * (total.value - link.value)).cwiseMax(0.0);
  m.std_error = torque_loop_factor * (total.std_error.cwiseAbs2() + link.std_error.cwiseAbs2()).cwiseSqrt();
  return m;
}

bool payload_found(const ArmEstimate& e) {
  const double m = e.mass.value(0);
  return m > 0.01 && m > 3.0 * e.mass.std_error(0);
}

std::string identified_setup_yaml(const DualArmSetup& setup, const Identification& id) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(setup.path);
  } catch (const YAML::Exception& e) {
    throw Error("cannot re-read the setup file '" + setup.path + "': " + e.what());
  }
  write_arm(root["arms"]["A"], setup.arm_A, id.A);
  write_arm(root["arms"]["B"], setup.arm_B, id.B);
  YAML::Emitter out;
  out << root;
  return "# " + setup.path + " with the drive blocks and payloads identified by reldyn identify from " + id.source +
         " (seed " + std::to_string(id.seed) + "; identification.json beside this file, docs/identification.md).\n" +
         out.c_str() + "\n";
}

namespace {

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json passes_json(const Identification& id) {
  json passes = json::array();
  for (const PassRecord& p : id.passes) {
    const auto tracker = [&](std::size_t a) { return p.fitted[a] ? "first pass" : "nominal"; };
    passes.push_back({{"attempt", p.attempt},
                      {"pass", p.first ? "first" : "full"},
                      {"bandwidth_share", p.bandwidth_share},
                      {"duration_s", p.duration_s},
                      {"amplitude_rad", p.amplitude_rad},
                      {"tracker", {{"A", tracker(0)}, {"B", tracker(1)}}},
                      {"outcome", p.outcome},
                      {"message", p.message.empty() ? json(nullptr) : json(p.message)},
                      {"max_tracking_error_rad", number_or_null(p.max_tracking_error_rad)}});
  }
  return {{"bandwidth_share", id.bandwidth_share}, {"passes", passes}};
}

}  // namespace

std::string identification_json(const DualArmSetup& setup, const Identification& id) {
  const double arm_seconds = 2.0 * id.duration_s;
  const json out = {{"source", id.source},
                    {"setup", setup.path},
                    {"seed", id.seed},
                    {"duration_s", id.duration_s},
                    {"cost", {{"excitation_wall_s", id.excitation_wall_s},
                              {"estimation_wall_s", id.estimation_wall_s},
                              {"wall_s_per_arm_second", (id.excitation_wall_s + id.estimation_wall_s) / std::max(arm_seconds, 1e-9)}}},
                    {"excitation", passes_json(id)},
                    {"dof", {{"A", setup.arm_A.dof}, {"B", setup.arm_B.dof}}},
                    {"arms", {{"A", arm_json(setup.arm_A, id.A)}, {"B", arm_json(setup.arm_B, id.B)}}}};
  return out.dump(1) + "\n";
}

}  // namespace reldyn::identify
