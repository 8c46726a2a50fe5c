// The robot loop's log: one record per answered measurement, pushed by the real-time thread into
// a SpscRing and written as a CSV row by the LogWriter thread. Internal to reldyn_robot_loop.
#pragma once

#include <array>
#include <cstdint>
#include <cstdio>
#include <string>

namespace reldyn::robot {

struct RobotLogRecord {
  double t = 0.0;        // s since the loop started (monotonic)
  double task_t = 0.0;   // s of the task (0 until commanding starts)
  std::uint8_t arm = 0;  // the arm answered: 0 = A, 1 = B
  std::uint8_t state = 0;  // WatchdogState
  std::uint16_t sequence = 0;  // the measurement's FRI counter
  std::uint8_t quality[2] = {0, 0};  // FRI quality of A and B's newest measurements
  float answer_latency_us = 0, compute_us = 0, other_age_ms = 0, ft_age_ms = 0;
  std::array<double, 14> q{}, dq{};            // as the controller used them, A's joints first
  std::array<double, 14> tau_controller{};     // the controller's additional torques
  std::array<double, 14> tau_sent{};           // after the watchdog (ramps, zero in monitor)
  std::array<double, 6> f_rel{}, f_rel_d{};    // measured and desired relative wrench, {2}
  std::array<double, 3> p_rel{}, p_rel_d{};    // controller's relative position and its target, {2}
  std::array<double, 6> ft_raw{};              // newest F/T record, N and N·m, sensor frame
  std::uint8_t collision_alarm = 0;            // a collision detector's alarm is raised (either arm)
  std::uint8_t collision_reacting = 0;         // the collision reaction's torques replace the controller's
  std::array<double, 14> tau_ext{};            // the observers' residuals, τ_ext estimates (N·m)
  std::array<double, 14> tau_fast{};           // their unexplained fast parts (the detectors' input)
  std::array<double, 3> f_hand_est{};          // the hand's estimated force at A's gripper (world, N)
  std::array<double, 3> yield_offset{};        // A's absolute target given way to it (world, m)
};

// The CSV header line and one record's row, both from one column table.
std::string robot_log_header();
void write_robot_log_row(std::FILE* file, const RobotLogRecord& record);

}  // namespace reldyn::robot
