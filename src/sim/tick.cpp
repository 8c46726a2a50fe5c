#include "tick.hpp"

namespace reldyn::sim {

namespace {

enum class Names { scalar, joints, xyz, twist };

struct Column {
  const char* name;
  Names names;
  void (*append)(const Tick&, std::vector<double>&);
};

template <typename V>
void append(std::vector<double>& out, const V& v) {
  for (Eigen::Index i = 0; i < v.size(); ++i) out.push_back(v(i));
}

// The one table of the log's columns.
const Column kColumns[] = {
    {"t", Names::scalar, [](const Tick& t, std::vector<double>& v) { v.push_back(t.t); }},
    {"q", Names::joints, [](const Tick& t, std::vector<double>& v) { append(v, t.q); }},
    {"dq", Names::joints, [](const Tick& t, std::vector<double>& v) { append(v, t.dq); }},
    {"tau", Names::joints, [](const Tick& t, std::vector<double>& v) { append(v, t.tau); }},
    {"p_rel", Names::xyz, [](const Tick& t, std::vector<double>& v) { append(v, t.p_rel); }},
    {"p_rel_d", Names::xyz, [](const Tick& t, std::vector<double>& v) { append(v, t.p_rel_d); }},
    {"rot_rel", Names::xyz, [](const Tick& t, std::vector<double>& v) { append(v, t.rot_rel); }},
    {"rot_err", Names::xyz, [](const Tick& t, std::vector<double>& v) { append(v, t.rot_err); }},
    {"v_rel", Names::twist, [](const Tick& t, std::vector<double>& v) { append(v, t.v_rel); }},
    {"v_rel_d", Names::twist, [](const Tick& t, std::vector<double>& v) { append(v, t.v_rel_d); }},
    {"f_rel", Names::twist, [](const Tick& t, std::vector<double>& v) { append(v, t.f_rel); }},
    {"f_rel_d", Names::twist, [](const Tick& t, std::vector<double>& v) { append(v, t.f_rel_d); }},
    {"f_contact_axis", Names::scalar, [](const Tick& t, std::vector<double>& v) { v.push_back(t.f_contact_axis); }},
    {"contact", Names::scalar, [](const Tick& t, std::vector<double>& v) { v.push_back(t.contact ? 1.0 : 0.0); }},
    {"normal_force", Names::scalar, [](const Tick& t, std::vector<double>& v) { v.push_back(t.normal_force); }},
    {"ref", Names::xyz, [](const Tick& t, std::vector<double>& v) { append(v, t.reference); }},
    {"door_A_angle", Names::scalar, [](const Tick& t, std::vector<double>& v) { v.push_back(t.door_A); }},
    {"max_torque_ratio", Names::scalar, [](const Tick& t, std::vector<double>& v) { v.push_back(t.max_torque_ratio); }},
    {"lambda_condition", Names::scalar, [](const Tick& t, std::vector<double>& v) { v.push_back(t.condition_number); }},
    {"door_B_angle", Names::scalar, [](const Tick& t, std::vector<double>& v) { v.push_back(t.door_B); }},
    {"tool", Names::xyz, [](const Tick& t, std::vector<double>& v) { append(v, t.tool); }},
    {"phase", Names::scalar, [](const Tick& t, std::vector<double>& v) { v.push_back(t.phase); }},
};

}  // namespace

Tick::Tick(int nA, int nB)
    : dof_A(nA), dof_B(nB), q(VectorX::Zero(nA + nB)), dq(VectorX::Zero(nA + nB)), tau(VectorX::Zero(nA + nB)),
      q_true(VectorX::Zero(nA + nB)),
      dq_true(VectorX::Zero(nA + nB)),
      p_rel(Vector3::Zero()), p_rel_d(Vector3::Zero()), rot_rel(Vector3::Zero()), rot_err(Vector3::Zero()),
      v_rel(Vector6::Zero()), v_rel_d(Vector6::Zero()), f_rel(Vector6::Zero()), f_rel_d(Vector6::Zero()) {}

std::vector<std::string> log_columns(const Tick& tick) {
  std::vector<std::string> names;
  for (const Column& c : kColumns) {
    const std::string n = c.name;
    switch (c.names) {
      case Names::scalar: names.push_back(n); break;
      case Names::joints:
        for (int i = 0; i < tick.dof_A; ++i) names.push_back(n + "_A" + std::to_string(i + 1));
        for (int i = 0; i < tick.dof_B; ++i) names.push_back(n + "_B" + std::to_string(i + 1));
        break;
      case Names::xyz:
        for (const char* a : {"x", "y", "z"}) names.push_back(n + "_" + a);
        break;
      case Names::twist:
        for (const char* a : {"x", "y", "z", "rx", "ry", "rz"}) names.push_back(n + "_" + a);
        break;
    }
  }
  return names;
}

void log_values(const Tick& tick, std::vector<double>& values) {
  values.clear();
  for (const Column& c : kColumns) c.append(tick, values);
}

}  // namespace reldyn::sim
