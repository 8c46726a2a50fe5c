// A run of Experiment 1 from the stand (issue #15), the simulator's side of the task sequence:
// it supplies what the robot's camera would (RGB-D frames at the camera's rate while the
// sequence perceives, through the perception), performs the grip's physics (the weld, only when
// the gripper really is at the gripping spot: the operator's check) and measures the ground
// truth (perception errors, contact onset, collisions). The phase logic is the control library's
// TaskSequencer, which sees only the robot's sensors. Internal to reldyn_sim.
#pragma once

#include <memory>
#include <string>

#include "reldyn/control/task_sequencer.hpp"
#include "reldyn/sim/runner.hpp"
#include "reldyn/vision/foam_spots.hpp"
#include "reldyn/plant/sensors.hpp"

namespace reldyn::sim {

class PlantCamera;

class SequencedTask {
 public:
  // plant: built from vision_plant_options(scenario, run), at rest at q; controller: the run's,
  // with the contact law. Resets the sequence (and the controller) at the plant's time.
  SequencedTask(const experiment::Scenario& scenario, const experiment::RunSpec& run, Plant& plant, HybridController& controller,
                const Pose& base_A, const VectorX& q);
  ~SequencedTask();

  // One control cycle: the camera if a frame is due, the sequence, the grip. Returns the torques.
  const VectorX& step(double t, const Measurement& m, Plant& plant, const ReferenceMotion* reference);
  // After every plant step: the contact onset and the chain, ground truth.
  void after_step(const Plant& plant);
  const TaskSequencer& sequencer() const { return sequencer_; }
  // The run's sequence metrics (and its failure); the camera's colour and depth pictures of the
  // last frame perception used, render_dir/<name>_camera.png and _depth.png (render_dir not empty).
  void finish(experiment::RunResult& result, const std::string& render_dir, const std::string& name) const;

 private:
  SpotDetection perceive(Plant& plant);
  void grip(Plant& plant);

  const experiment::Scenario& scenario_;
  std::unique_ptr<PlantCamera> camera_;
  vision::FoamSpotConfig perception_;
  vision::RgbdFrame frame_;
  vision::FoamSpots spots_;
  double next_frame_ = 0.0;
  int frames_ = 0;
  TaskSequencer sequencer_;
  Vector3 true_spots_[2];
  Pose chain_rest_;
  double attach_along_ = 0.0;  // the true gripping spot along the chain
  double onset_time_ = experiment::SequenceResult::kNone;  // the sponge's first touch
  experiment::SequenceResult truth_;
};

}  // namespace reldyn::sim
