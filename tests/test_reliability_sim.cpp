// Reliability at run time and of scenario files (docs/reliability.md): non-finite sensor
// readings never reach the motors, the strict scenario schema, and a soak run of the chain
// cleaning task under random disturbances of the reference arm (reduced length here;
// RELDYN_SOAK_S=600 runs the documented 10-minute one).
#include <gtest/gtest.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <sstream>

#include "reldyn/control/hybrid_controller.hpp"
#include "reldyn/core/error.hpp"
#include "reldyn/backends/arm_backend.hpp"
#include "reldyn/sim/runner.hpp"
#include "reldyn/experiment/run_log.hpp"
#include "test_support.hpp"

namespace reldyn::testing {
namespace {

namespace fs = std::filesystem;

fs::path temp_dir() {
  static const fs::path dir = fs::temp_directory_path() / ("reldyn_reliability_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

// ---- sensor faults ----------------------------------------------------------------------------

class SensorFaults : public ::testing::Test {
 protected:
  SensorFaults() : setup_(load_dual_arm_setup(reference_setup())) {
    DualArm d = make_dual_arm(setup_, ArmBackend::fast);
    config_.position_axes = Vector3(1, 0, 1);
    config_.kp = Vector6::Constant(100);
    config_.kv = Vector6::Constant(20);
    config_.kp_force = Vector6::Constant(0.2);
    config_.ki_force = Vector6::Constant(5);
    config_.posture_kp = VectorX::Constant(14, 10);
    config_.posture_kd = VectorX::Constant(14, 2);
    config_.torque_limit.resize(14);
    config_.torque_limit << d.arm_A().info().limits.effort, d.arm_B().info().limits.effort;
    std::mt19937 rng(1);
    q_.resize(14);
    q_ << random_configuration(d.arm_A(), rng, 0.5), random_configuration(d.arm_B(), rng, 0.5);
    dq_ = random_vector(14, rng, 0.2);
    DualArmData data = d.make_data();
    d.compute(q_, dq_, {}, data);
    target_.position = data.relative.position + Vector3(0.01, 0, 0);
    target_.rotation = data.relative.rotation;
    target_.wrench << 0, 10, 0, 0, 0, 0;
    ft_.force = Vector3(1, -8, 2);
    ft_.torque = Vector3(0.1, 0.2, -0.1);
  }

  HybridController controller() {
    HybridController c(make_dual_arm(setup_, ArmBackend::fast), config_);
    c.reset(q_);
    return c;
  }

  DualArmSetup setup_;
  HybridControllerConfig config_;
  VectorX q_, dq_;
  RelativeTarget target_;
  FtReading ft_;
};

// A NaN/Inf F/T reading: the last finite reading is used (same torque as repeating it), the
// step reports the fault, and the torque is finite.
TEST_F(SensorFaults, NonFiniteForceTorqueHoldsTheLastReading) {
  HybridController a = controller(), b = controller();
  a.step(q_, dq_, ft_, target_);
  b.step(q_, dq_, ft_, target_);
  EXPECT_EQ(a.data().fault, nullptr);
  for (const double bad : {std::nan(""), double(INFINITY), -double(INFINITY)}) {
    FtReading broken = ft_;
    broken.force.y() = bad;
    const VectorX tau = a.step(q_, dq_, broken, target_);
    const VectorX want = b.step(q_, dq_, ft_, target_);
    ASSERT_TRUE(tau.allFinite());
    EXPECT_EQ(tau, want);
    ASSERT_NE(a.data().fault, nullptr);
    EXPECT_NE(std::string(a.data().fault).find("F/T"), std::string::npos);
    broken = ft_;
    broken.torque.z() = bad;
    ASSERT_TRUE(a.step(q_, dq_, broken, target_).allFinite());
    b.step(q_, dq_, ft_, target_);
  }
  EXPECT_EQ(a.data().faults, 6);
  a.step(q_, dq_, ft_, target_);
  EXPECT_EQ(a.data().fault, nullptr);  // recovers on the next finite reading
  EXPECT_FALSE(a.data().force_integral.hasNaN());
}

// A NaN encoder reading (position or velocity): the hold torque, gravity of the last finite
// state within the limits; nothing in the controller's state becomes NaN; then it recovers.
TEST_F(SensorFaults, NonFiniteJointStateHoldsGravity) {
  HybridController c = controller();
  c.step(q_, dq_, ft_, target_);
  VectorX gravity(14);
  gravity << c.arm_A_terms().gravity, c.arm_B_terms().gravity;
  for (int joint : {0, 6, 9, 13}) {
    for (bool velocity : {false, true}) {
      VectorX q = q_, dq = dq_;
      (velocity ? dq : q)(joint) = std::nan("");
      const VectorX& tau = c.step(q, dq, ft_, target_);
      ASSERT_TRUE(tau.allFinite());
      EXPECT_LT((tau - gravity.cwiseMax(-config_.torque_limit).cwiseMin(config_.torque_limit)).norm(), 1e-12);
      ASSERT_NE(c.data().fault, nullptr);
      EXPECT_NE(std::string(c.data().fault).find("joint state"), std::string::npos);
    }
  }
  EXPECT_FALSE(c.data().force_integral.hasNaN());
  EXPECT_TRUE(c.step(q_, dq_, ft_, target_).allFinite());
  EXPECT_EQ(c.data().fault, nullptr);
}

// A target that is not finite makes the torque non-finite: the step holds gravity instead.
TEST_F(SensorFaults, NonFiniteTorqueIsNeverApplied) {
  HybridController c = controller();
  RelativeTarget bad = target_;
  bad.acceleration(2) = std::nan("");
  ASSERT_TRUE(c.step(q_, dq_, ft_, bad).allFinite());
  ASSERT_NE(c.data().fault, nullptr);
  EXPECT_NE(std::string(c.data().fault).find("torque not finite"), std::string::npos);
}

// ---- scenario files: strict schema ---------------------------------------------------------------

// chain_cleaning.yaml with one change, written to a temporary file (setup path made absolute).
std::string scenario_with(const std::function<void(YAML::Node&)>& change, const std::string& name) {
  YAML::Node root = YAML::LoadFile(source_path("scenarios/chain_cleaning.yaml"));
  root["setup"] = source_path("models/dual_lwr4.yaml");
  change(root);
  YAML::Emitter out;
  out << root;
  const fs::path path = temp_dir() / (name + ".yaml");
  std::ofstream(path) << out.c_str() << "\n";
  return path.string();
}

void expect_scenario_error(const std::function<void(YAML::Node&)>& change, const std::string& name,
                           const std::vector<std::string>& parts) {
  SCOPED_TRACE(name);
  const std::string path = scenario_with(change, name);
  try {
    experiment::load_scenario(path);
    ADD_FAILURE() << "no reldyn::Error";
  } catch (const Error& e) {
    const std::string message = e.what();
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    EXPECT_NE(message.find(path), std::string::npos) << message;
    for (const std::string& p : parts) EXPECT_NE(message.find(p), std::string::npos) << message << " lacks " << p;
  }
}

TEST(ScenarioSchema, TheUnchangedScenarioLoads) {
  const experiment::Scenario s = experiment::load_scenario(scenario_with([](YAML::Node&) {}, "unchanged"));
  EXPECT_EQ(s.name, "chain_cleaning");
  EXPECT_FALSE(s.runs.empty());
}

// Found by fuzz_scenario (its input is kept in the corpus): yaml-cpp's message for a bad escape
// quotes the raw character (a line break), which made the error two lines.
TEST(ScenarioSchema, MalformedYamlIsOneLine) {
  const std::string path = source_path("tests/fuzz/corpus/scenario/regression-escape-in-yaml-error.yaml");
  try {
    experiment::load_scenario(path);
    ADD_FAILURE() << "no reldyn::Error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("malformed YAML"), std::string::npos) << e.what();
  }
}

TEST(ScenarioSchema, UnknownKeys) {
  expect_scenario_error([](YAML::Node& r) { r["durration_s"] = 3; }, "unknown_top", {"durration_s"});
  expect_scenario_error([](YAML::Node& r) { r["plant"]["timestpe"] = 0.001; }, "unknown_plant", {"timestpe"});
  expect_scenario_error([](YAML::Node& r) { r["configurations"]["default"]["kp_forse"] = 1; }, "unknown_conf",
                        {"kp_forse"});
  expect_scenario_error([](YAML::Node& r) { r["sensor"]["noise"] = 1; }, "unknown_sensor", {"noise"});
  expect_scenario_error([](YAML::Node& r) { r["runs"][0]["rate"] = 125; }, "unknown_run", {"rate"});
}

TEST(ScenarioSchema, WrongTypes) {
  expect_scenario_error([](YAML::Node& r) { r["duration_s"] = "long"; }, "duration_text", {"duration_s"});
  expect_scenario_error([](YAML::Node& r) { r["plant"] = 3; }, "plant_scalar", {"plant"});
  expect_scenario_error([](YAML::Node& r) { r["task"]["wrench"] = "10"; }, "wrench_text", {"task.wrench"});
  expect_scenario_error([](YAML::Node& r) { r["task"]["position_axes"].push_back(1); }, "axes_size",
                        {"task.position_axes"});
  expect_scenario_error([](YAML::Node& r) { r["runs"] = "all"; }, "runs_text", {"runs"});
  expect_scenario_error([](YAML::Node& r) { r["sensor"]["delay_cycles"] = 1.5; }, "delay_fraction",
                        {"sensor.delay_cycles"});
}

TEST(ScenarioSchema, RatesAndDurationsMustBePositive) {
  for (const double bad : {0.0, -1.0}) {
    const std::string tag = bad == 0 ? "zero" : "negative";
    expect_scenario_error([=](YAML::Node& r) { r["duration_s"] = bad; }, "duration_" + tag, {"duration_s"});
    expect_scenario_error([=](YAML::Node& r) { r["plant"]["timestep"] = bad; }, "timestep_" + tag, {"plant.timestep"});
    expect_scenario_error([=](YAML::Node& r) { r["runs"][0]["rate_hz"] = bad; }, "rate_" + tag, {"rate_hz"});
  }
  expect_scenario_error([](YAML::Node& r) { r["settle_s"] = -1; }, "settle_negative", {"settle_s"});
  expect_scenario_error([](YAML::Node& r) { r["sensor"]["delay_cycles"] = -1; }, "delay_negative",
                        {"sensor.delay_cycles"});
  expect_scenario_error([](YAML::Node& r) { r["sensor"]["noise_N"] = -0.5; }, "noise_negative", {"sensor.noise_N"});
  expect_scenario_error([](YAML::Node& r) { r["runs"][0]["rate_hz"] = 300; }, "rate_not_dividing", {"rate_hz"});
}

TEST(ScenarioSchema, GainsMustBeFinite) {
  for (const char* bad : {".nan", ".inf", "-.inf"}) {
    expect_scenario_error([=](YAML::Node& r) { r["configurations"]["default"]["kp"][0] = YAML::Load(bad); },
                          std::string("kp_") + (bad[1] == 'n' ? "nan" : bad[0] == '-' ? "minf" : "inf"),
                          {"configurations.default.kp"});
  }
  expect_scenario_error([](YAML::Node& r) { r["configurations"]["default"]["posture_kp"] = YAML::Load(".nan"); },
                        "posture_nan", {"posture_kp"});
  expect_scenario_error([](YAML::Node& r) { r["configurations"]["default"]["kv"][0] = -1; }, "kv_negative",
                        {"kv"});
}

// ---- soak ---------------------------------------------------------------------------------------

long resident_kb() {
  std::ifstream statm("/proc/self/statm");
  long size = 0, resident = 0;
  statm >> size >> resident;
  return resident * (sysconf(_SC_PAGESIZE) / 1024);
}

// The chain cleaning task at 125 Hz while the reference arm is dragged around by a seeded
// random combination of slow motions and an elbow push: no divergence, contact held, torques
// within limits, no drift of the relative task (the position error of the
// last third is no worse than the first third's), resident memory flat after the first quarter.
TEST(Soak, ChainCleaningUnderRandomDisturbances) {
  const char* env = std::getenv("RELDYN_SOAK_S");
  const double duration = env ? std::atof(env) : 12.0;
  experiment::Scenario s = experiment::load_scenario(source_path("scenarios/chain_cleaning.yaml"));
  s.duration_s = duration;
  s.settle_s = 3.0;
  std::mt19937 rng(2026);
  std::uniform_real_distribution<double> unit(-1, 1), period(4, 15);
  experiment::DisturbanceSpec d;
  d.name = "random";
  d.attractor = true;
  d.stiffness = 300;
  d.damping = 40;
  d.start_s = 1.0;
  for (int i = 0; i < 4; ++i) {
    experiment::AttractorComponent c;
    c.axis = Vector3(unit(rng), unit(rng), 0.5 * unit(rng)).normalized();
    c.amplitude = 0.04 + 0.04 * std::abs(unit(rng));
    c.period_s = period(rng);
    d.components.push_back(c);
  }
  d.push = true;
  d.push_link = "lwr_link_4";
  d.push_force = Vector3(10 * unit(rng), 10 * unit(rng), 20);
  d.push_start_s = 2.0;
  d.push_period_s = period(rng);
  s.disturbances["random"] = d;
  experiment::RunSpec run;
  run.name = "soak";
  run.configuration = "default";
  run.disturbance = "random";
  run.rate_hz = 125;
  sim::RunOptions options;
  options.snapshots = 0;
  experiment::MemoryLog log;
  options.log = &log;
  long rss_quarter = 0, rss_end = 0;
  options.progress = [&](double f) {
    if (rss_quarter == 0 && f >= 0.25) rss_quarter = resident_kb();
    rss_end = resident_kb();
  };
  const experiment::RunResult r = sim::run_scenario_run(s, run, options);
  ASSERT_FALSE(r.diverged) << r.failure;
  EXPECT_GE(r.contact_fraction, 0.95);
  EXPECT_LT(r.max_torque_ratio, 1.0 + 1e-12);
  EXPECT_GT(r.reference_travel, 0.03);  // the reference arm really moved
  EXPECT_LT(rss_end - rss_quarter, 2048) << "resident memory grew by " << rss_end - rss_quarter << " kB";

  // Drift: relative position error (position axes) in the first and last thirds after settling.
  const auto column = [&](const std::string& n) -> const std::vector<double>& {
    const auto it = std::find(log.names().begin(), log.names().end(), n);
    EXPECT_NE(it, log.names().end()) << n;
    return log.columns().at(static_cast<std::size_t>(it - log.names().begin()));
  };
  const std::vector<double>&t_col = column("t"), &x = column("p_rel_x"), &z = column("p_rel_z"),
                            &xd = column("p_rel_d_x"), &zd = column("p_rel_d_z"), &fy = column("f_rel_y");
  double sum[2] = {0, 0}, force_sum[2] = {0, 0};
  long count[2] = {0, 0};
  const double span = (duration - s.settle_s) / 3.0;
  for (std::size_t i = 0; i < t_col.size(); ++i) {
    const double t = t_col[i];
    const int third = t < s.settle_s + span ? 0 : (t >= duration - span ? 1 : -1);
    if (t < s.settle_s || third < 0) continue;
    sum[third] += std::pow(x[i] - xd[i], 2) + std::pow(z[i] - zd[i], 2);
    force_sum[third] += fy[i];
    ++count[third];
  }
  ASSERT_GT(count[0], 0);
  ASSERT_GT(count[1], 0);
  const double rms_first = std::sqrt(sum[0] / count[0]), rms_last = std::sqrt(sum[1] / count[1]);
  std::printf("soak %.0f s: contact %.3f, f_rms %.2f N, position rms first/last third %.2f/%.2f mm, "
              "measured force mean first/last %.2f/%.2f N, RSS %ld -> %ld kB\n",
              duration, r.contact_fraction, r.force_rms_error, 1e3 * rms_first, 1e3 * rms_last,
              force_sum[0] / count[0], force_sum[1] / count[1], rss_quarter, rss_end);
  EXPECT_LT(rms_last, 1.5 * rms_first + 1e-3);
  EXPECT_LT(std::abs(force_sum[1] / count[1] - force_sum[0] / count[0]), 2.0);
}

// The robustness sweep's delayed cases (docs/reliability.md §2): the default chain-cleaning
// configuration at 125 Hz with 2 control cycles of measurement delay on q, q̇ and F/T keeps
// contact. With unified_projected, whose motion gain is
// (Λ⁻¹)_ΩΩ Λ_ΩΩ ≈ 5.6 while the sponge is off the chain, the same case diverges.
TEST(Delay, ChainCleaningSurvivesTwoCyclesAt125Hz) {
  experiment::Scenario s = experiment::load_scenario(source_path("scenarios/chain_cleaning.yaml"));
  s.duration_s = 3.0;
  s.settle_s = 1.5;
  s.sensor.delay_cycles = 2;
  s.plant.drive = false;  // the robustness sweep's ideal plant (the drive train adds a command latency)
  experiment::RunSpec run;
  run.name = "delay";
  run.configuration = "default_ideal";
  run.disturbance = "none";
  run.rate_hz = 125;
  sim::RunOptions options;
  options.snapshots = 0;
  ASSERT_EQ(s.configurations.at("default_ideal").config.force_law, ForceLaw::unified);
  const experiment::RunResult r = sim::run_scenario_run(s, run, options);
  ASSERT_FALSE(r.diverged) << r.failure;
  EXPECT_GE(r.contact_fraction, 0.95);
  EXPECT_LT(r.force_rms_error, 0.5);

  s.configurations.at("default_ideal").config.force_law = ForceLaw::unified_projected;
  const experiment::RunResult projected = sim::run_scenario_run(s, run, options);
  EXPECT_TRUE(projected.diverged) << "unified_projected now survives 2 cycles of delay: update docs/reliability.md";
}

}  // namespace
}  // namespace reldyn::testing
