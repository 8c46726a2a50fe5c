#include "robot_log.hpp"

#include <cstddef>

#include "core/component_names.hpp"

namespace reldyn::robot {

namespace {

constexpr int kArmDof = 7;  // the LWR's joints (RobotLogRecord holds 2 x 7)

struct Column {
  const char* name;
  Components names;
  double (*value)(const RobotLogRecord&, std::size_t);
};

// The one table of the log's columns.
const Column kColumns[] = {
    {"t", Components::scalar, [](const RobotLogRecord& r, std::size_t) { return r.t; }},
    {"task_t", Components::scalar, [](const RobotLogRecord& r, std::size_t) { return r.task_t; }},
    {"arm", Components::scalar, [](const RobotLogRecord& r, std::size_t) { return double(r.arm); }},
    {"state", Components::scalar, [](const RobotLogRecord& r, std::size_t) { return double(r.state); }},
    {"sequence", Components::scalar, [](const RobotLogRecord& r, std::size_t) { return double(r.sequence); }},
    {"quality_A", Components::scalar, [](const RobotLogRecord& r, std::size_t) { return double(r.quality[0]); }},
    {"quality_B", Components::scalar, [](const RobotLogRecord& r, std::size_t) { return double(r.quality[1]); }},
    {"answer_latency_us", Components::scalar, [](const RobotLogRecord& r, std::size_t) { return double(r.answer_latency_us); }},
    {"compute_us", Components::scalar, [](const RobotLogRecord& r, std::size_t) { return double(r.compute_us); }},
    {"other_age_ms", Components::scalar, [](const RobotLogRecord& r, std::size_t) { return double(r.other_age_ms); }},
    {"ft_age_ms", Components::scalar, [](const RobotLogRecord& r, std::size_t) { return double(r.ft_age_ms); }},
    {"q", Components::joints, [](const RobotLogRecord& r, std::size_t i) { return r.q[i]; }},
    {"dq", Components::joints, [](const RobotLogRecord& r, std::size_t i) { return r.dq[i]; }},
    {"tau_controller", Components::joints, [](const RobotLogRecord& r, std::size_t i) { return r.tau_controller[i]; }},
    {"tau_sent", Components::joints, [](const RobotLogRecord& r, std::size_t i) { return r.tau_sent[i]; }},
    {"f_rel", Components::twist, [](const RobotLogRecord& r, std::size_t i) { return r.f_rel[i]; }},
    {"f_rel_d", Components::twist, [](const RobotLogRecord& r, std::size_t i) { return r.f_rel_d[i]; }},
    {"p_rel", Components::xyz, [](const RobotLogRecord& r, std::size_t i) { return r.p_rel[i]; }},
    {"p_rel_d", Components::xyz, [](const RobotLogRecord& r, std::size_t i) { return r.p_rel_d[i]; }},
    {"ft_raw", Components::twist, [](const RobotLogRecord& r, std::size_t i) { return r.ft_raw[i]; }},
    {"collision_alarm", Components::scalar, [](const RobotLogRecord& r, std::size_t) { return double(r.collision_alarm); }},
    {"collision_reacting", Components::scalar, [](const RobotLogRecord& r, std::size_t) { return double(r.collision_reacting); }},
    {"tau_ext", Components::joints, [](const RobotLogRecord& r, std::size_t i) { return r.tau_ext[i]; }},
    {"tau_fast", Components::joints, [](const RobotLogRecord& r, std::size_t i) { return r.tau_fast[i]; }},
    {"f_hand_est", Components::xyz, [](const RobotLogRecord& r, std::size_t i) { return r.f_hand_est[i]; }},
    {"yield_offset", Components::xyz, [](const RobotLogRecord& r, std::size_t i) { return r.yield_offset[i]; }},
};

}  // namespace

std::string robot_log_header() {
  std::string header;
  for (const Column& c : kColumns) {
    for (const std::string& name : component_names(c.name, c.names, kArmDof, kArmDof)) header += (header.empty() ? "" : ",") + name;
  }
  return header;
}

void write_robot_log_row(std::FILE* file, const RobotLogRecord& record) {
  bool first = true;
  for (const Column& c : kColumns) {
    const auto count = static_cast<std::size_t>(component_count(c.names, kArmDof, kArmDof));
    for (std::size_t i = 0; i < count; ++i) {
      std::fprintf(file, first ? "%.9g" : ",%.9g", c.value(record, i));
      first = false;
    }
  }
  std::fputc('\n', file);
}

}  // namespace reldyn::robot
