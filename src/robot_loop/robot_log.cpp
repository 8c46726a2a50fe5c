#include "robot_log.hpp"

#include <cstddef>

namespace reldyn::robot {

namespace {

enum class Names { scalar, joints, xyz, twist };

struct Column {
  const char* name;
  Names names;
  std::size_t count;
  double (*value)(const RobotLogRecord&, std::size_t);
};

// The one table of the log's columns.
const Column kColumns[] = {
    {"t", Names::scalar, 1, [](const RobotLogRecord& r, std::size_t) { return r.t; }},
    {"task_t", Names::scalar, 1, [](const RobotLogRecord& r, std::size_t) { return r.task_t; }},
    {"arm", Names::scalar, 1, [](const RobotLogRecord& r, std::size_t) { return double(r.arm); }},
    {"state", Names::scalar, 1, [](const RobotLogRecord& r, std::size_t) { return double(r.state); }},
    {"sequence", Names::scalar, 1, [](const RobotLogRecord& r, std::size_t) { return double(r.sequence); }},
    {"quality_A", Names::scalar, 1, [](const RobotLogRecord& r, std::size_t) { return double(r.quality[0]); }},
    {"quality_B", Names::scalar, 1, [](const RobotLogRecord& r, std::size_t) { return double(r.quality[1]); }},
    {"answer_latency_us", Names::scalar, 1, [](const RobotLogRecord& r, std::size_t) { return double(r.answer_latency_us); }},
    {"compute_us", Names::scalar, 1, [](const RobotLogRecord& r, std::size_t) { return double(r.compute_us); }},
    {"other_age_ms", Names::scalar, 1, [](const RobotLogRecord& r, std::size_t) { return double(r.other_age_ms); }},
    {"ft_age_ms", Names::scalar, 1, [](const RobotLogRecord& r, std::size_t) { return double(r.ft_age_ms); }},
    {"q", Names::joints, 14, [](const RobotLogRecord& r, std::size_t i) { return r.q[i]; }},
    {"dq", Names::joints, 14, [](const RobotLogRecord& r, std::size_t i) { return r.dq[i]; }},
    {"tau_controller", Names::joints, 14, [](const RobotLogRecord& r, std::size_t i) { return r.tau_controller[i]; }},
    {"tau_sent", Names::joints, 14, [](const RobotLogRecord& r, std::size_t i) { return r.tau_sent[i]; }},
    {"f_rel", Names::twist, 6, [](const RobotLogRecord& r, std::size_t i) { return r.f_rel[i]; }},
    {"f_rel_d", Names::twist, 6, [](const RobotLogRecord& r, std::size_t i) { return r.f_rel_d[i]; }},
    {"p_rel", Names::xyz, 3, [](const RobotLogRecord& r, std::size_t i) { return r.p_rel[i]; }},
    {"p_rel_d", Names::xyz, 3, [](const RobotLogRecord& r, std::size_t i) { return r.p_rel_d[i]; }},
    {"ft_raw", Names::twist, 6, [](const RobotLogRecord& r, std::size_t i) { return r.ft_raw[i]; }},
};

std::string column_name(const Column& c, std::size_t i) {
  static const char* const kXyz[] = {"x", "y", "z"};
  static const char* const kTwist[] = {"x", "y", "z", "rx", "ry", "rz"};
  const std::string n = c.name;
  switch (c.names) {
    case Names::scalar: return n;
    case Names::joints: return n + (i < 7 ? "_A" : "_B") + std::to_string(i % 7 + 1);
    case Names::xyz: return n + "_" + kXyz[i];
    case Names::twist: return n + "_" + kTwist[i];
  }
  return n;
}

}  // namespace

std::string robot_log_header() {
  std::string header;
  for (const Column& c : kColumns) {
    for (std::size_t i = 0; i < c.count; ++i) header += (header.empty() ? "" : ",") + column_name(c, i);
  }
  return header;
}

void write_robot_log_row(std::FILE* file, const RobotLogRecord& record) {
  bool first = true;
  for (const Column& c : kColumns) {
    for (std::size_t i = 0; i < c.count; ++i) {
      std::fprintf(file, first ? "%.9g" : ",%.9g", c.value(record, i));
      first = false;
    }
  }
  std::fputc('\n', file);
}

}  // namespace reldyn::robot
