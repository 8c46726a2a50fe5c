// `reldyn terms SETUP.yaml --q ... [--dq ...] [--u ...] [--singularity none|clamp|damped]`: every
// modular term for one configuration, as one JSON object (the contract is in docs/cli.md).
#include <cmath>
#include <iostream>
#include <optional>
#include <sstream>
#include <utility>

#include "cli_common.hpp"
#include "reldyn/backends/terms_report.hpp"
#include "reldyn/core/error.hpp"

namespace reldyn::cli {

namespace {

struct TermsOptions {
  std::string setup;
  std::string q, dq, u;
  std::string backend = "kdl";
  std::string singularity = "none";
  double min_eigenvalue = OperationalSpaceOptions{}.min_eigenvalue;
};

nlohmann::json pose_json(const Pose& pose) { return {{"p", vector_json(pose.position)}, {"R", to_json(pose.rotation)}}; }

// One value of the report as JSON: matrices as nested rows, vectors flat, absent ones null.
struct JsonValue {
  nlohmann::json operator()(const std::string& v) const { return v; }
  nlohmann::json operator()(double v) const { return v; }
  nlohmann::json operator()(bool v) const { return v; }
  nlohmann::json operator()(const Pose& v) const { return pose_json(v); }
  template <class Derived>
  nlohmann::json operator()(const Eigen::MatrixBase<Derived>& v) const {
    if constexpr (Derived::ColsAtCompileTime == 1) {
      return vector_json(v);
    } else {
      return to_json(v);
    }
  }
  template <class T>
  nlohmann::json operator()(const std::optional<T>& v) const {
    return v ? (*this)(*v) : nlohmann::json(nullptr);
  }
};

nlohmann::json terms_json(const TermsReport& t) {
  nlohmann::json out = nlohmann::json::object();
  visit_terms(t, [&out](const char* key, const auto& value) { out[key] = JsonValue{}(value); });
  for (const auto& [name, arm] : {std::pair{"A", &t.A}, std::pair{"B", &t.B}}) {
    nlohmann::json a = nlohmann::json::object();
    visit_arm_terms(*arm, [&a](const char* key, const auto& value) { a[key] = JsonValue{}(value); });
    out["arms"][name] = a;
  }
  return out;
}

void run_terms(const TermsOptions& options) {
  const DualArmSetup setup = load_dual_arm_setup(options.setup);
  DualArm dual_arm = make_dual_arm(setup, enum_from_name<ArmBackend>(options.backend));
  OperationalSpaceOptions op;
  op.singularity = enum_from_name<SingularityHandling>(options.singularity);
  // Checked whatever the singularity handling, as the controller and Python check it.
  if (!(std::isfinite(options.min_eigenvalue) && options.min_eigenvalue > 0.0)) {
    std::ostringstream value;
    value << options.min_eigenvalue;
    throw Error("--min-eigenvalue must be finite and > 0, got " + value.str());
  }
  op.min_eigenvalue = options.min_eigenvalue;
  const Eigen::Index n = dual_arm.dof();
  const VectorX q = vector_option("--q", options.q, n);
  const VectorX dq = vector_option("--dq", options.dq, n);
  const Vector6 u = vector_option("--u", options.u, 6);
  DualArmData data = dual_arm.make_data();
  std::cout << terms_json(terms_report(setup, dual_arm, data, q, dq, u, op)).dump(2) << "\n";
}

}  // namespace

void add_terms_command(CLI::App& app) {
  auto options = std::make_shared<TermsOptions>();
  CLI::App* cmd = app.add_subcommand("terms", "Print every modular term for one configuration as JSON");
  cmd->add_option("setup", options->setup, "Setup YAML file (e.g. models/dual_lwr4.yaml)")->required();
  cmd->add_option("--q", options->q, "Joint positions q_A then q_B, comma separated (rad)")->required();
  cmd->add_option("--dq", options->dq, "Joint velocities, comma separated (rad/s); default zeros");
  cmd->add_option("--u", options->u, "Commanded relative acceleration [linear; angular] in {2}; default zeros");
  cmd->add_option("--backend", options->backend, "Arm backend: kdl, mujoco or fast");
  cmd->add_option("--singularity", options->singularity,
                  "Λ_R where J_R loses rank: none (Lambda_R, Jbar_R and tau are null there), clamp or damped");
  cmd->add_option("--min-eigenvalue", options->min_eigenvalue, "σ_min of clamp and damped (1/kg, 1/(kg·m²))");
  cmd->callback([options] { run_terms(*options); });
}

}  // namespace reldyn::cli
