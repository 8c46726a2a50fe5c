#include "identification_output.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <tuple>

#include "cli_common.hpp"
#include "reldyn/backends/arm_backend.hpp"

namespace reldyn::cli {

namespace {

void print_arm(const char* name, const ArmSetup& arm, const identify::ArmEstimate& e) {
  const double k = identify::armature_factor(arm);
  std::printf("arm %s  joint  armature (kg·m²)     viscous (N·m·s/rad)  Coulomb (N·m)        residual RMS (N·m)\n", name);
  for (Eigen::Index i = 0; i < e.armature.value.size(); ++i) {
    std::printf("        A%-4d  %7.4f ± %-9.4f  %7.4f ± %-9.4f  %7.4f ± %-9.4f  %.4f of %.3f\n", static_cast<int>(i + 1),
                k * e.armature.value(i), k * e.armature.std_error(i), e.viscous.value(i), e.viscous.std_error(i),
                e.coulomb.value(i), e.coulomb.std_error(i), e.residual_rms(i), e.torque_rms(i));
  }
  if (identify::friction_separated(e)) {
    const identify::Estimate mv = identify::motor_friction(e.viscous, e.link_viscous, k);
    const identify::Estimate mc = identify::motor_friction(e.coulomb, e.link_coulomb, k);
    std::printf("        joint  link viscous         link Coulomb         motor viscous        motor Coulomb (torque sensors)\n");
    for (Eigen::Index i = 0; i < e.viscous.value.size(); ++i) {
      std::printf("        A%-4d  %7.4f ± %-9.4f  %7.4f ± %-9.4f  %7.4f ± %-9.4f  %7.4f ± %-9.4f\n", static_cast<int>(i + 1),
                  e.link_viscous.value(i), e.link_viscous.std_error(i), e.link_coulomb.value(i), e.link_coulomb.std_error(i),
                  mv.value(i), mv.std_error(i), mc.value(i), mc.std_error(i));
    }
  }
  std::printf("        payload %.4f ± %.4f kg, COM [%.4f, %.4f, %.4f] m (tip frame)%s\n", e.mass.value(0), e.mass.std_error(0),
              e.com.value(0), e.com.value(1), e.com.value(2), identify::payload_found(e) ? "" : " — none found");
}

// The plots need Debian's python3 and the installed plotting package (not on every robot PC).
bool plotting_available() {
  return std::filesystem::exists("/usr/bin/python3") && std::filesystem::exists(share_dir() / "python" / "reldyn_plots");
}

}  // namespace

int fit_decimation(double period_s) { return std::max(1, static_cast<int>(std::lround(0.005 / period_s))); }

void fit_and_write(const DualArmSetup& setup, const identify::ArmRecording& A, const identify::ArmRecording& B,
                   identify::Identification& id, const IdentificationFit& fit, const std::filesystem::path& out) {
  identify::EstimatorOptions eo = fit.estimator;
  eo.decimation = fit_decimation(A.period_s);
  identify::check_estimator_options(eo);
  const auto start = std::chrono::steady_clock::now();
  for (auto [estimate, arm, recording, name] :
       {std::tuple{&id.A, &setup.arm_A, &A, "A"}, std::tuple{&id.B, &setup.arm_B, &B, "B"}}) {
    if (fit.progress) progress_bar(std::string("fitting arm ") + name, 0.0);
    const auto model = make_arm_model(setup, *arm, ArmBackend::fast);
    eo.armature_floor = identify::prior_armature_floor(*arm);
    *estimate = identify::estimate_arm(*model, *recording, eo);
    if (fit.progress) progress_bar(std::string("fitting arm ") + name, 1.0), std::fprintf(stderr, "\n");
  }
  id.estimation_wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  write_file(out / "identified.yaml", identify::identified_setup_yaml(setup, id));
  write_file(out / "identification.json", identify::identification_json(setup, id));
  print_arm("A", setup.arm_A, id.A);
  print_arm("B", setup.arm_B, id.B);
  std::printf("cost: %.3f s wall per arm-second of excitation (excitation %.1f s, fit %.1f s)\n",
              (id.excitation_wall_s + id.estimation_wall_s) / (2.0 * id.duration_s), id.excitation_wall_s, id.estimation_wall_s);
  std::fflush(stdout);
  if (fit.plots) {
    if (plotting_available()) {
      create_output_dir(out / "plots");
      plot("identification", out);
    } else {
      std::cerr << "reldyn: note: no plots (they need /usr/bin/python3 and " << (share_dir() / "python" / "reldyn_plots").string()
                << ")\n";
    }
  }
  std::printf("setup:  %s\nresult: %s\n", (out / "identified.yaml").c_str(), (out / "identification.json").c_str());
}

}  // namespace reldyn::cli
