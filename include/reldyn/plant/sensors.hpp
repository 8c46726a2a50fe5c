// The robot's sensors as the controller receives them: encoders and the raw F/T reading, with
// white noise and a measurement delay of whole control cycles. No allocation per reading.
#pragma once

#include <random>
#include <vector>

#include "reldyn/experiment/scenario.hpp"
#include "reldyn/plant/plant.hpp"

namespace reldyn::sim {

struct Measurement {
  VectorX q, dq;
  FtReading ft;  // raw: contact + tool weight + offset (+ noise)
};

class SimulatedSensors {
 public:
  SimulatedSensors(const experiment::SensorSpec& spec, int dof);
  // Samples the plant now; returns the sample of delay_cycles control cycles ago (the first
  // sample until that many have been taken).
  const Measurement& measure(const Plant& plant);

 private:
  const experiment::SensorSpec& spec_;
  std::vector<Measurement> ring_;  // delay_cycles + 1 samples
  std::size_t newest_ = 0;
  bool started_ = false;
  std::mt19937 rng_{777};
  std::normal_distribution<double> gauss_{0.0, 1.0};
};

}  // namespace reldyn::sim
