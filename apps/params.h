#pragma once
/// All of trolleybot's parameters, loaded from config/params.yaml plus
/// `--set key=value` overrides, into the options struct of each module.

#include <string>
#include <vector>

#include "hw/sim/sim_options.h"
#include "skills/target_options.h"
#include "world_model/options.h"

namespace trolleybot::apps {

struct Params {
  world_model::WorldModelOptions world_model;
  skills::SkillsOptions skills;
  hw::sim::SimOptions sim;
};

/// Loads `path` (sections world_model, skills, sim; each optional) and applies
/// overrides "section.key=value" in order. Throws InputError naming the file,
/// line and key of anything unknown or out of range.
Params loadParams(const std::string& path, const std::vector<std::string>& overrides = {});

/// The params.yaml shipped with the source tree (TROLLEYBOT_CONFIG_DIR).
std::string defaultParamsPath();

}  // namespace trolleybot::apps
