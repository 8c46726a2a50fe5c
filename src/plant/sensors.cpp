#include "reldyn/plant/sensors.hpp"

namespace reldyn::sim {

using namespace reldyn::experiment;  // the scenario's types

SimulatedSensors::SimulatedSensors(const SensorSpec& spec, int dof)
    : spec_(spec), ring_(static_cast<std::size_t>(spec.delay_cycles) + 1, Measurement{VectorX(dof), VectorX(dof), {}}) {}

const Measurement& SimulatedSensors::measure(const Plant& plant) {
  newest_ = started_ ? (newest_ + 1) % ring_.size() : 0;
  Measurement& m = ring_[newest_];
  plant.joint_state(m.q, m.dq);
  plant.ft_reading(m.ft.force, m.ft.torque);
  if (spec_.noise_N > 0) {
    for (int i = 0; i < 3; ++i) m.ft.force(i) += spec_.noise_N * gauss_(rng_);
  }
  if (spec_.noise_Nm > 0) {
    for (int i = 0; i < 3; ++i) m.ft.torque(i) += spec_.noise_Nm * gauss_(rng_);
  }
  if (!started_) {
    for (Measurement& other : ring_) other = m;
    started_ = true;
  }
  return ring_[(newest_ + 1) % ring_.size()];  // the oldest
}

}  // namespace reldyn::sim
