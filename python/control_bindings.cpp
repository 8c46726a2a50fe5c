// reldyn.Controller: the hybrid force/position controller of the relative task (eq. 23-27),
// with its own copy of the dual arm's stand-alone models, as a real controller has.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <memory>
#include <variant>

#include "bindings.hpp"
#include "reldyn/control/controller_settings.hpp"
#include "reldyn/core/error.hpp"
#include "reldyn/experiment/arm_capsules.hpp"

namespace py = pybind11;

namespace reldyn::python {

namespace {

// A Python value in the representation of the setting's type (controller_settings.hpp): numbers,
// bools and strings as they are, arrays as float64 (a number fills a vector), a reldyn.Pose.
SettingValue setting_value(py::handle value, const ControllerSetting& s) {
  const std::string where = "controller: '" + s.key + "' ";
  switch (s.type) {
    case SettingType::flag:
      if (!py::isinstance<py::bool_>(value)) throw Error(where + "must be True or False");
      return value.cast<bool>();
    case SettingType::name:
    case SettingType::text:
      if (!py::isinstance<py::str>(value)) throw Error(where + "must be a string");
      return value.cast<std::string>();
    case SettingType::pose:
      if (!py::isinstance<Pose>(value)) throw Error(where + "must be a reldyn.Pose");
      return value.cast<Pose>();
    case SettingType::joint_vector:
      if (value.is_none()) return VectorX();
      break;
    default:
      break;
  }
  py::array_t<double> a;
  try {
    a = py::module_::import("numpy").attr("asarray")(value, "float64");
  } catch (const py::error_already_set&) {
    throw Error(where + "must be numeric");
  }
  if (py::isinstance<py::bool_>(value)) throw Error(where + "must be numeric");
  if (a.ndim() == 0) return a.at();
  if (s.type == SettingType::matrix) {
    if (a.ndim() != 2 || a.shape(0) != 3 || a.shape(1) != 3) throw Error(where + "must be a 3 x 3 matrix");
    return Matrix3(a.cast<MatrixX>());
  }
  if (a.ndim() != 1) throw Error(where + "must be a number or a vector");
  return a.cast<VectorX>();
}

py::object setting_object(const SettingValue& v) {
  return std::visit([](const auto& x) { return py::cast(x); }, v);
}

// A measured vector: None gives zeros, the size must match (the CLI's wording), but
// non-finite entries are passed on to the controller, which holds a safe output.
VectorX measured(const char* option, const std::optional<VectorX>& v, Eigen::Index size) {
  if (v && v->size() != size) {
    throw Error(std::string(option) + " has " + std::to_string(v->size()) + " values, expected " +
                std::to_string(size));
  }
  return v ? *v : VectorX::Zero(size);
}

class PyController {
 public:
  PyController(py::handle dual_arm, const py::kwargs& config)
      : dual_arm_(dual_arm_of(dual_arm)), setup_(dual_arm_setup_of(dual_arm)) {
    configure(config);
  }

  // Applies the given settings to the current ones and rebuilds the controller, which
  // resets its state (force integral, posture, F/T bias).
  void configure(const py::kwargs& changes) {
    HybridControllerConfig config = config_;
    for (const auto& [key_handle, value] : changes) {
      const std::string key = key_handle.cast<std::string>();
      if (key == "constraints") {
        set_constraints(config, value);
        continue;
      }
      const ControllerSetting* setting = find_controller_setting(key);
      if (!setting) throw Error("controller: unknown setting '" + key + "'");
      try {
        set_controller_setting(config, *setting, setting_value(value, *setting), dual_arm_.dof());
      } catch (const Error& e) {
        const std::string message = e.what();
        throw Error(message.rfind("controller: ", 0) == 0 ? message : "controller: '" + key + "' " + message);
      }
    }
    // The distance rows' capsules, fitted to the setup's URDFs as a scenario's are.
    if (config.constraints.arm_distance && config.constraints.geometry.empty())
      config.constraints.geometry = experiment::arm_geometry(setup_);
    controller_ = std::make_unique<HybridController>(dual_arm_, config);
    config_ = config;
  }

  // constraints={"joint_position": {"margin_rad": 0.05}, "torque": True, ...}: the scenario files'
  // nested form of the constraint_* settings.
  void set_constraints(HybridControllerConfig& config, py::handle value) const {
    if (!py::isinstance<py::dict>(value)) throw Error("controller: 'constraints' must be a dict");
    const auto set = [&](const std::string& family, const std::string& field, py::handle v) {
      const char* key = constraint_setting_key(family, field);
      const std::string where = "controller: 'constraints." + family + (field.empty() ? "" : "." + field) + "' ";
      if (!key) throw Error(where + "is not a known key");
      const ControllerSetting& setting = *find_controller_setting(key);
      try {
        set_controller_setting(config, setting, setting_value(v, setting), dual_arm_.dof());
      } catch (const Error& e) {
        const std::string message = e.what();
        throw Error(message.rfind("controller: ", 0) == 0 ? message : where + message);
      }
    };
    for (const auto& [family_handle, v] : value.cast<py::dict>()) {
      const std::string family = py::str(family_handle);
      if (!py::isinstance<py::dict>(v)) {
        set(family, "", v);
        continue;
      }
      set(family, "", py::bool_(true));
      for (const auto& [field, fv] : v.cast<py::dict>()) {
        const std::string name = py::str(field);
        set(family, name, name == "pairs" ? pair_text(fv, "controller: 'constraints." + family + ".pairs' ") : fv);
      }
    }
  }

  // pairs=[["A:lwr_link_5", "B:lwr_link_5"], ...] as the setting's text "A:lwr_link_5 B:lwr_link_5, ...",
  // as a scenario file's list becomes; a string ("auto" or that text) as it is.
  static py::object pair_text(py::handle value, const std::string& where) {
    if (py::isinstance<py::str>(value)) return py::reinterpret_borrow<py::object>(value);
    if (!py::isinstance<py::sequence>(value)) throw Error(where + "must be \"auto\" or a list of [link, link] pairs");
    std::string out;
    for (const py::handle pair : value.cast<py::sequence>()) {
      if (py::isinstance<py::str>(pair) || !py::isinstance<py::sequence>(pair) || py::len(pair) != 2)
        throw Error(where + "must be a list of [link, link] pairs");
      const py::sequence links = pair.cast<py::sequence>();
      for (const py::handle link : links) {
        if (!py::isinstance<py::str>(link)) throw Error(where + "must name each link as a string");
      }
      out += (out.empty() ? "" : ", ") + links[0].cast<std::string>() + " " + links[1].cast<std::string>();
    }
    if (out.empty()) throw Error(where + "names no pair");
    return py::str(out);
  }

  py::dict config() const {
    py::dict out;
    for (const ControllerSetting& s : controller_settings()) out[s.key.c_str()] = setting_object(s.get(config_));
    return out;
  }

  void reset(const VectorX& q) { controller_->reset(checked("q", q, dual_arm_.dof())); }

  // The last step's fault text (static in the controller), or None.
  py::object fault() const {
    const char* text = controller_->data().fault;
    return text == nullptr ? py::object(py::none()) : py::object(py::str(text));
  }

  VectorX step(const VectorX& q, const std::optional<VectorX>& dq, const std::optional<VectorX>& position,
               const std::optional<MatrixX>& rotation, const std::optional<VectorX>& velocity,
               const std::optional<VectorX>& acceleration, const std::optional<VectorX>& wrench,
               const std::optional<VectorX>& ft_force, const std::optional<VectorX>& ft_torque,
               const std::optional<Pose>& absolute_pose, const std::optional<VectorX>& absolute_velocity) {
    const Eigen::Index n = dual_arm_.dof();
    // Measurements (joint state, F/T reading) may be non-finite: the controller's fault
    // handling takes over (fault, faults). Only their sizes are bad input.
    const VectorX qv = measured("q", q, n);
    const VectorX dqv = measured("dq", dq, n);
    RelativeTarget target;
    target.position = checked("position", position, 3);
    if (rotation) {
      if (rotation->rows() != 3 || rotation->cols() != 3) throw Error("controller: rotation must be 3 x 3");
      target.rotation = *rotation;
    }
    target.velocity = checked("velocity", velocity, 6);
    target.acceleration = checked("acceleration", acceleration, 6);
    target.wrench = checked("wrench", wrench, 6);
    FtReading ft;
    ft.force = measured("ft_force", ft_force, 3);
    ft.torque = measured("ft_torque", ft_torque, 3);
    AbsoluteTarget absolute;
    if (absolute_pose) absolute.pose = *absolute_pose;
    absolute.velocity = checked("absolute_velocity", absolute_velocity, 6);
    return controller_->step(qv, dqv, ft, target, absolute_pose ? &absolute : nullptr);
  }

  const HybridControllerData& data() const { return controller_->data(); }
  const HybridControllerConfig& settings() const { return config_; }

  void set_external_torques(const VectorX& tau_ext) {
    controller_->set_external_torques(checked("tau_ext", tau_ext, dual_arm_.dof()));
  }

 private:
  DualArm dual_arm_;  // a copy: the controller owns its arm models
  DualArmSetup setup_;
  HybridControllerConfig config_;
  std::unique_ptr<HybridController> controller_;
};

template <typename T>
auto output(T HybridControllerData::*field) {
  return [field](const PyController& c) { return c.data().*field; };
}

// The class docstring: what the controller is, then every setting from controller_settings().
std::string controller_doc() {
  static const char* types[] = {"number", "bool", "name", "vector", "per joint", "3 x 3", "reldyn.Pose", "text"};
  std::string doc = R"doc(Hybrid force/position controller of the relative task (eq. 23-27).

Controller(dual_arm, **settings)

dual_arm: a reldyn.DualArm; the controller keeps its own copy of both arm models. Settings are
keyword arguments with the keys of a scenario file's configurations (configure() changes them,
config lists them). A vector takes one number for every entry; a per-joint setting n entries,
one number, or None (= none). Sign conventions: the include file
reldyn/control/hybrid_controller.hpp. Raises reldyn.Error for a bad setting.

Safe behaviour (docs/reliability.md section 4): a non-finite F/T reading is replaced by the
last finite one, a non-finite joint state or torque makes the step output gravity torques;
fault, faults, saturated, max_torque_ratio, condition_number and regularised report it.

Limits as constraints (docs/constraints.md): constraints={"joint_position": {"margin_rad": 0.05},
"joint_velocity": {"fraction": 0.9}, "torque": True, "arm_distance": {"min_m": 0.05, "pairs": "auto",
"omega": 10}} sets the constraint_* settings below, as a scenario file's constraints mapping does;
joint limits default to the URDF's, the distance rows' capsules are fitted to the dual arm's setup
(its URDFs' collision geometry; pairs also as a list [["A:lwr_link_5", "B:lwr_link_5"], ...]).

Settings:
)doc";
  for (const ControllerSetting& s : controller_settings()) {
    std::string type = types[static_cast<int>(s.type)];
    if (s.type == SettingType::vector) type = std::to_string(s.size) + " values";
    if (s.type == SettingType::name) type = choices_text(s.choices);
    doc += "  " + s.key + " (" + type + "): " + s.help + "\n";
  }
  return doc;
}

}  // namespace

void bind_control(py::module_& m) {
  // The settings' part of the docstring comes from the one settings table.
  static const std::string doc = controller_doc();
  m.def("constraint_setting_key", [](const std::string& family, const std::string& field) -> py::object {
    const char* key = constraint_setting_key(family, field);
    return key ? py::object(py::str(key)) : py::object(py::none());
  }, py::arg("family"), py::arg("field") = "",
        "The constraint_* setting that constraints={family: {field: ...}} sets (field \"\": the family's own), or None.");
  py::class_<PyController>(m, "Controller", doc.c_str())
      .def(py::init<py::handle, const py::kwargs&>(), py::arg("dual_arm"))
      .def("configure", &PyController::configure,
           "Changes the given settings (keyword arguments, as in the constructor); resets the "
           "controller's state, so call reset(q) afterwards.")
      .def_property_readonly("config", &PyController::config, "Every setting, as a dict.")
      .def("reset", &PyController::reset, py::arg("q"),
           "Clears the force integral and sets the null-space posture to q (n,).")
      .def("step", &PyController::step, py::arg("q"), py::arg("dq") = py::none(), py::kw_only(),
           py::arg("position") = py::none(), py::arg("rotation") = py::none(),
           py::arg("velocity") = py::none(), py::arg("acceleration") = py::none(),
           py::arg("wrench") = py::none(), py::arg("ft_force") = py::none(), py::arg("ft_torque") = py::none(),
           py::arg("absolute_pose") = py::none(), py::arg("absolute_velocity") = py::none(),
           R"doc(One control cycle; returns the joint torques (n,).

q, dq: measured joint state (n,). Desired relative motion in {2}: position (3,), rotation
(3 x 3), velocity and acceleration (6,), wrench (6,, tool on environment); defaults zero /
identity. ft_force, ft_torque (3,): the F/T sensor's raw reading, environment on tool, in the
sensor frame; the controller removes the tool's weight (tool_mass at tool_com), the bias
(ft_bias) and low-pass filters it (ft_lowpass_hz) as configured — by default it uses it as is. absolute_pose (reldyn.Pose of A's tip in {1}) and absolute_velocity
(6,) enable the reference arm's absolute task (needs absolute_task=True). Units SI (m, rad,
m/s, rad/s, N, N·m); the torques are N·m.

q, dq, ft_force and ft_torque are measurements: non-finite entries do not raise but are
handled by the controller (F/T: the last finite reading is held; joint state: gravity
torques of the last finite state are output), and fault says so. Wrong sizes and
non-finite targets raise reldyn.Error; so does a configuration where J_R loses rank with
singularity="none".)doc")
      .def_property_readonly("tau", output(&HybridControllerData::tau), "Applied torques of the last step (n,).")
      .def_property_readonly("tau_requested", output(&HybridControllerData::tau_requested),
                             "Torques before saturation (n,).")
      .def_property_readonly("tau0", output(&HybridControllerData::tau0), "Null-space torque before projection (n,).")
      .def_property_readonly("error", output(&HybridControllerData::error), "Pose error [2p3 − p_d; φ] in {2} (6,).")
      .def_property_readonly("wrench_measured", output(&HybridControllerData::wrench_measured),
                             "f_R, tool on environment, in {2} (6,).")
      .def_property_readonly("position_command", output(&HybridControllerData::position_command), "f*_P (6,).")
      .def_property_readonly("force_command", output(&HybridControllerData::force_command), "f*_F (6,).")
      .def_property_readonly("task_wrench", output(&HybridControllerData::task_wrench),
                             "F applied through J_Rᵀ (6,).")
      .def_property_readonly("force_integral", output(&HybridControllerData::force_integral),
                             "∫(f_R − f_d) dt in {2} (6,).")
      .def_property_readonly("posture", output(&HybridControllerData::posture), "Null-space posture q_d (n,).")
      .def_property_readonly("saturated", output(&HybridControllerData::saturated),
                             "Whether the last step clamped a torque.")
      .def_property_readonly("max_torque_ratio", output(&HybridControllerData::max_torque_ratio),
                             "max |τ_requested| / limit of the last step (0 without torque_limit, and in "
                             "a step that held gravity torques).")
      .def_property_readonly("constraints", [](const PyController& c) {
        const ConstraintData& k = c.data().constraints;
        py::dict out;
        out["status"] = qp::status_name(k.status);
        out["infeasible"] = k.infeasible;
        out["active"] = k.active;
        out["iterations"] = k.iterations;
        out["infeasible_cycles"] = k.infeasible_cycles;
        out["active_max"] = k.active_max;
        out["iterations_max"] = k.iterations_max;
        out["tau_unconstrained"] = k.tau_unconstrained;
        // The cycle's QP in the torque change (docs/constraints.md), its objective whole, and its solution.
        qp::Problem p = k.problem;
        p.H = objective_matrix(k);
        out["problem"] = py::dict(py::arg("H") = p.H, py::arg("g") = p.g, py::arg("A") = p.A, py::arg("lower") = p.lower,
                                  py::arg("upper") = p.upper, py::arg("x_lower") = p.x_lower, py::arg("x_upper") = p.x_upper);
        out["solution"] = k.solver.result().x;
        out["objective"] = qp::objective(p, k.solver.result().x);
        out["external_torque"] = k.external_torque;
        if (c.settings().constraints.arm_distance) {
          const ArmDistanceData& d = k.arm_distance;
          const ArmGeometry& g = c.settings().constraints.geometry;
          py::list pairs;
          for (const auto& pair : d.pairs) pairs.append(py::make_tuple(g.capsules[pair[0]].link, g.capsules[pair[1]].link));
          VectorX distance(static_cast<Eigen::Index>(d.pairs.size()));  // every pair's, exact (the law computes the near ones')
          pair_distances(g, d, distance);
          out["arm_distance"] = py::dict(py::arg("pairs") = pairs, py::arg("distance") = distance,
                                         py::arg("min_distance") = d.min_distance, py::arg("active") = d.active,
                                         py::arg("first_row") = k.first_extra_row);
        }
        return out;
      }, "The constrained law's last QP (with constraint_* settings on): status (\"optimal\", "
         "\"least_violation\", ...), infeasible, active limits, iterations, since reset() infeasible_cycles, "
         "active_max and iterations_max, tau_unconstrained, the law's torques before the QP, and the QP itself: problem {H, g, A, lower, "
         "upper, x_lower, x_upper} (reldyn.solve_qp's arguments), solution and objective; external_torque, the τ_ext the "
         "law was given (set_external_torques); with constraint_arm_distance, arm_distance {pairs: (link, link) per "
         "capsule pair, distance per pair (m, surface to surface, at the state the rows are taken from), min_distance, "
         "active: rows the unconstrained torques violate, first_row: the pairs' first row of problem A}.")
      .def("set_external_torques", &PyController::set_external_torques, py::arg("tau_ext"),
           "The joint torques (n,) of external forces other than the tool's contact the F/T reading measures (a "
           "momentum observer's residual, reldyn.MomentumObserver, less that contact), which the constrained law "
           "counts, with the measured contact, in its predicted joint accelerations from the next step on, with "
           "constraint_external_torque=True (constraints={\"external_torque\": True}); zeros after reset(). "
           "Raises reldyn.Error for a wrong size or a non-finite entry.")
      .def_property_readonly("fault", &PyController::fault,
                             "What went wrong in the last step (str), e.g. \"F/T reading not finite: "
                             "holding the last finite reading\", or None.")
      .def_property_readonly("faults", output(&HybridControllerData::faults),
                             "Number of steps with a fault since the last reset() (int).")
      .def_property_readonly("ft_force", [](const PyController& c) { return c.data().ft.force; },
                             "The processed F/T force (3,), N, in the sensor frame, of the last step (tool weight "
                             "and bias removed, filtered).")
      .def_property_readonly("ft_torque", [](const PyController& c) { return c.data().ft.torque; },
                             "The processed F/T moment (3,), N·m, in the sensor frame, of the last step.")
      .def_property_readonly("last_ft_force", [](const PyController& c) { return c.data().last_ft.force; },
                             "The F/T force (3,), N, in the sensor frame, that the controller used last: the "
                             "last finite reading (zeros before any).")
      .def_property_readonly("last_ft_torque", [](const PyController& c) { return c.data().last_ft.torque; },
                             "The F/T moment (3,), N·m, in the sensor frame, that the controller used last.")
      .def_property_readonly("condition_number",
                             [](const PyController& c) { return c.data().relative.op.condition_number; },
                             "‖Λ_R⁻¹‖₁ ‖Λ_R‖₁ of the unregularised Λ_R⁻¹ in the last step that computed the "
                             "model (exact inertia; 0 with inertia=\"paper\"; not updated by a step that "
                             "held gravity for a non-finite joint state).")
      .def_property_readonly("regularised", [](const PyController& c) { return c.data().relative.op.regularised; },
                             "Whether the singularity handling changed Λ_R in the last step that computed "
                             "the model.");
}

}  // namespace reldyn::python
