// reldyn.Controller: the hybrid force/position controller of the relative task (eq. 23-27),
// with its own copy of the dual arm's stand-alone models, as a real controller has.
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <functional>
#include <map>
#include <memory>

#include "bindings.hpp"
#include "reldyn/control/hybrid_controller.hpp"
#include "reldyn/core/error.hpp"

namespace py = pybind11;

namespace reldyn::python {

namespace {

// A setting as a float64 array of `size` entries (a number fills every entry) or, with
// rows > 0, a rows x size matrix. Throws reldyn::Error naming the key.
MatrixX setting_array(py::handle value, const std::string& key, Eigen::Index size, Eigen::Index rows = 0) {
  py::array_t<double> a;
  try {
    a = py::module_::import("numpy").attr("asarray")(value, "float64");
  } catch (const py::error_already_set&) {
    throw Error("controller: '" + key + "' must be numeric");
  }
  if (rows == 0 && a.ndim() == 0) return MatrixX::Constant(size, 1, a.at());
  const bool ok = rows == 0 ? (a.ndim() == 1 && a.shape(0) == size)
                            : (a.ndim() == 2 && a.shape(0) == rows && a.shape(1) == size);
  if (!ok) {
    throw Error("controller: '" + key + "' must be " +
                (rows == 0 ? "a number or " + std::to_string(size) + " values"
                           : "a " + std::to_string(rows) + " x " + std::to_string(size) + " matrix"));
  }
  return rows == 0 ? MatrixX(a.cast<VectorX>()) : a.cast<MatrixX>();
}

std::string setting_choice(py::handle value, const std::string& key) {
  if (!py::isinstance<py::str>(value)) throw Error("controller: '" + key + "' must be a string");
  return value.cast<std::string>();
}

// A measured vector: None gives zeros, the size must match (the CLI's message), but
// non-finite entries are passed on to the controller, which holds a safe output.
VectorX measured(const char* option, const std::optional<VectorX>& v, Eigen::Index size) {
  if (v && v->size() != size) {
    throw Error(std::string(option) + " has " + std::to_string(v->size()) + " values, expected " +
                std::to_string(size));
  }
  return v ? *v : VectorX::Zero(size);
}

// Each setting's name, how to read it into the config and how to show it. Joint-space
// settings have n = dof entries; an empty array means "none" for them.
struct Setting {
  std::function<void(HybridControllerConfig&, py::handle, const std::string&, int)> set;
  std::function<py::object(const HybridControllerConfig&)> get;
};

template <typename V>
Setting vector_setting(V HybridControllerConfig::*field) {
  return {[field](HybridControllerConfig& c, py::handle v, const std::string& key, int) {
            c.*field = setting_array(v, key, V::RowsAtCompileTime);
          },
          [field](const HybridControllerConfig& c) { return py::cast(c.*field); }};
}

Setting joint_setting(VectorX HybridControllerConfig::*field) {
  return {[field](HybridControllerConfig& c, py::handle v, const std::string& key, int n) {
            c.*field = v.is_none() ? VectorX() : VectorX(setting_array(v, key, n));
          },
          [field](const HybridControllerConfig& c) { return py::cast(c.*field); }};
}

// A scalar setting as T; throws reldyn::Error naming the key.
template <typename T>
T setting_scalar(py::handle value, const std::string& key) {
  try {
    return value.cast<T>();
  } catch (const py::cast_error&) {
    throw Error("controller: '" + key + "' has the wrong type");
  }
}

template <typename T>
Setting scalar_setting(T HybridControllerConfig::*field) {
  return {[field](HybridControllerConfig& c, py::handle v, const std::string& key, int) {
            c.*field = setting_scalar<T>(v, key);
          },
          [field](const HybridControllerConfig& c) { return py::cast(c.*field); }};
}

const std::map<std::string, Setting>& settings() {
  using C = HybridControllerConfig;
  static const std::map<std::string, Setting> table = {
      {"jacobian",
       {[](C& c, py::handle v, const std::string& k, int) {
          c.op.jacobian = parse_options(setting_choice(v, k), "exact").jacobian;
        },
        [](const C& c) {
          return py::cast(c.op.jacobian == RelativeJacobian::relative ? "relative" : "identity_wrench");
        }}},
      {"inertia",
       {[](C& c, py::handle v, const std::string& k, int) {
          c.op.inertia = parse_options("relative", setting_choice(v, k)).inertia;
        },
        [](const C& c) { return py::cast(c.op.inertia == InertiaFormula::exact ? "exact" : "paper"); }}},
      {"singularity",
       {[](C& c, py::handle v, const std::string& k, int) {
          c.op.singularity = parse_singularity(setting_choice(v, k));
        },
        [](const C& c) { return py::cast(singularity_name(c.op.singularity)); }}},
      {"min_eigenvalue",
       {[](C& c, py::handle v, const std::string& k, int) {
          c.op.min_eigenvalue = checked_min_eigenvalue(setting_scalar<double>(v, k));
        },
        [](const C& c) { return py::cast(c.op.min_eigenvalue); }}},
      {"composition",
       {[](C& c, py::handle v, const std::string& k, int) {
          const std::string name = setting_choice(v, k);
          if (name != "paper" && name != "unified" && name != "unified_projected") {
            throw Error("controller: unknown composition '" + name + "' (paper, unified or unified_projected)");
          }
          c.composition = name == "paper"     ? ForceComposition::paper
                          : name == "unified" ? ForceComposition::unified
                                              : ForceComposition::unified_projected;
        },
        [](const C& c) {
          return py::cast(c.composition == ForceComposition::paper     ? "paper"
                          : c.composition == ForceComposition::unified ? "unified"
                                                                       : "unified_projected");
        }}},
      {"rate_hz", scalar_setting(&C::rate_hz)},
      {"coriolis", scalar_setting(&C::coriolis)},
      {"absolute_task", scalar_setting(&C::absolute_task)},
      {"task_rotation",
       {[](C& c, py::handle v, const std::string& k, int) { c.task_rotation = setting_array(v, k, 3, 3); },
        [](const C& c) { return py::cast(c.task_rotation); }}},
      {"position_axes", vector_setting(&C::position_axes)},
      {"orientation_axes", vector_setting(&C::orientation_axes)},
      {"kp", vector_setting(&C::kp)},
      {"kv", vector_setting(&C::kv)},
      {"kp_force", vector_setting(&C::kp_force)},
      {"ki_force", vector_setting(&C::ki_force)},
      {"kd_force", vector_setting(&C::kd_force)},
      {"integral_limit", vector_setting(&C::integral_limit)},
      {"absolute_kp", vector_setting(&C::absolute_kp)},
      {"absolute_kd", vector_setting(&C::absolute_kd)},
      {"posture_kp", joint_setting(&C::posture_kp)},
      {"posture_kd", joint_setting(&C::posture_kd)},
      {"torque_limit", joint_setting(&C::torque_limit)},
      {"payload_mass",
       {[](C& c, py::handle v, const std::string& k, int) { c.payload_A.mass = setting_scalar<double>(v, k); },
        [](const C& c) { return py::cast(c.payload_A.mass); }}},
      {"payload_com",
       {[](C& c, py::handle v, const std::string& k, int) { c.payload_A.com = setting_array(v, k, 3); },
        [](const C& c) { return py::cast(c.payload_A.com); }}},
      {"payload_inertia",
       {[](C& c, py::handle v, const std::string& k, int) { c.payload_A.inertia = setting_array(v, k, 3, 3); },
        [](const C& c) { return py::cast(c.payload_A.inertia); }}},
      {"sensor_in_tool",
       {[](C& c, py::handle v, const std::string& k, int) {
          if (!py::isinstance<Pose>(v)) throw Error("controller: '" + k + "' must be a reldyn.Pose");
          c.sensor_in_tool = v.cast<Pose>();
        },
        [](const C& c) { return py::cast(c.sensor_in_tool); }}},
  };
  return table;
}

class PyController {
 public:
  PyController(py::handle dual_arm, const py::kwargs& config) : dual_arm_(dual_arm_of(dual_arm)) {
    configure(config);
  }

  // Applies the given settings to the current ones and rebuilds the controller, which
  // resets its state (force integral, posture).
  void configure(const py::kwargs& changes) {
    HybridControllerConfig config = config_;
    for (const auto& [key_handle, value] : changes) {
      const std::string key = key_handle.cast<std::string>();
      const auto it = settings().find(key);
      if (it == settings().end()) throw Error("controller: unknown setting '" + key + "'");
      it->second.set(config, value, key, dual_arm_.dof());
    }
    controller_ = std::make_unique<HybridController>(dual_arm_, config);
    config_ = config;
  }

  py::dict config() const {
    py::dict out;
    for (const auto& [key, setting] : settings()) out[key.c_str()] = setting.get(config_);
    return out;
  }

  void reset(const VectorX& q) { controller_->reset(checked("--q", q, dual_arm_.dof())); }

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
    const VectorX qv = measured("--q", q, n);
    const VectorX dqv = measured("--dq", dq, n);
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

 private:
  DualArm dual_arm_;  // a copy: the controller owns its arm models
  HybridControllerConfig config_;
  std::unique_ptr<HybridController> controller_;
};

template <typename T>
auto output(T HybridControllerData::*field) {
  return [field](const PyController& c) { return c.data().*field; };
}

}  // namespace

void bind_control(py::module_& m) {
  py::class_<PyController>(m, "Controller", R"doc(Hybrid force/position controller of the relative task (eq. 23-27).

Controller(dual_arm, **settings)

dual_arm: a reldyn.DualArm; the controller keeps its own copy of both arm models. settings
(see configure()): jacobian ("relative" | "identity_wrench"), inertia ("exact" | "paper"),
singularity ("none" | "clamp" | "damped") and min_eigenvalue (σ_min, 1/kg resp. 1/(kg·m²),
finite and > 0, default 1e-3): Λ_R where J_R loses rank, as in DualArm.terms() (with "none"
a step at such a configuration raises reldyn.Error), composition ("unified" |
"unified_projected" | "paper"), rate_hz, task_rotation (3 x 3), position_axes and
orientation_axes (3 entries, 1 = position-, 0 = force-controlled), kp, kv, kp_force, ki_force,
kd_force, integral_limit, absolute_kp, absolute_kd (6 entries or one number, task axes),
coriolis, absolute_task (bool), posture_kp, posture_kd, torque_limit (n entries or one
number; None = none), sensor_in_tool (reldyn.Pose), payload_mass (kg), payload_com (3, m, in
{2}) and payload_inertia (3 x 3, kg·m² about the COM, {2} axes): a load held by arm A, added to
A's own terms (inertia, Coriolis, gravity). Sign conventions: the include file
reldyn/control/hybrid_controller.hpp. Raises reldyn.Error for a bad setting.

Safe behaviour (docs/reliability.md section 4): a non-finite F/T reading is replaced by the
last finite one, a non-finite joint state or torque makes the step output gravity torques;
fault, faults, saturated, max_torque_ratio, condition_number and regularised report it.)doc")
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
identity. ft_force, ft_torque (3,): F/T reading, environment on tool, in the sensor frame,
tool weight removed. absolute_pose (reldyn.Pose of A's tip in {1}) and absolute_velocity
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
      .def_property_readonly("fault", &PyController::fault,
                             "What went wrong in the last step (str), e.g. \"F/T reading not finite: "
                             "holding the last finite reading\", or None.")
      .def_property_readonly("faults", output(&HybridControllerData::faults),
                             "Number of steps with a fault since the last reset() (int).")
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
