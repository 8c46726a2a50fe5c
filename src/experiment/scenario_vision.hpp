// The scenario sections of Experiment 1 from the stand (reldyn/experiment/vision_task.hpp), for the
// strict loader in scenario.cpp. Internal to reldyn_experiment.
#pragma once

#include <map>
#include <string>

#include "reldyn/control/controller_settings.hpp"
#include "reldyn/experiment/scenario.hpp"
#include "strict_yaml.hpp"

namespace reldyn::experiment {

// The top-level sections load_scenario() hands over.
inline const char* const kVisionSections[] = {"seed", "markers", "camera", "perception", "sequence"};

// Controller settings the scenario determines itself, and where (scenario.cpp).
const std::map<std::string, std::string>& scenario_owned_settings();
// A YAML value in the representation of the setting's type (scenario.cpp).
SettingValue setting_value(const yaml::Reader& r, const YAML::Node& n, const std::string& key, const ControllerSetting& s);

// plant.stand: where the chain lies at the start.
void read_stand(const yaml::Reader& r, const YAML::Node& node, Scenario& s);
// seed, markers, camera, perception, sequence (after plant and configurations; dof: the dual
// arm's joints, for the free-motion law's joint settings).
void read_vision_task(const yaml::Reader& r, const YAML::Node& root, int dof, Scenario& s);

}  // namespace reldyn::experiment
