#pragma once
/// All of trolleybot's parameters: the built-in defaults (each module's
/// OptionTable), optionally a parameter file, then `--set key=value`
/// overrides, into the options struct of each module.

#include <ostream>
#include <string>
#include <vector>

#include "common/robot_model.h"
#include "hw/sim/sim_options.h"
#include "skills/target_options.h"
#include "world_model/options.h"

namespace trolleybot::apps {

struct Params {
  RobotModel robot;  ///< also sim.robot: the simulator simulates this robot
  world_model::WorldModelOptions world_model;
  skills::SkillsOptions skills;
  hw::sim::SimOptions sim;
};

/// Loads `path` (sections robot, world_model, skills, sim; each optional; "" = the
/// built-in defaults only) and applies overrides "section.key=value" in
/// order. Throws InputError naming the file, line and key (or the --set
/// argument) of anything unknown or out of range.
Params loadParams(const std::string& path, const std::vector<std::string>& overrides = {});

/// loadParams on a parameter file's text (`source` names it in the errors).
Params parseParamsText(const std::string& text, const std::string& source,
                       const std::vector<std::string>& overrides = {});

/// The defaults as a commented parameter file (config/params.yaml is this
/// text; `trolleybot params` prints it).
void writeDefaultParams(std::ostream& os);

}  // namespace trolleybot::apps
