#pragma once
/// Options of the skills — target generation (paper Sec. IV-A), planning
/// and control (Sec. IV-D) — filled from the `skills` section of
/// params.yaml. The robot's limits are not here: they are robot.base.

#include <string>

#include "common/option_table.h"
#include "skills/control/path_follower.h"
#include "skills/planning/hybrid_astar.h"

namespace trolleybot::skills {

struct TargetOptions {
  double lambda2 = 0.8;                ///< λ2 of Eq. 6: viewpoint distance factor
  double frontier_split_length = 2.0;  ///< [m] frontier segments longer than this are halved
  bool isValid(std::string* why) const;
};

struct SkillsOptions {
  TargetOptions targets;
  HybridAStarOptions planning;
  /// The controller's tuning; its limits come from robot.base (nmpcOptionsFor).
  NmpcOptions nmpc;
  PathFollowerOptions follower;
};

const OptionTable<SkillsOptions>& skillsOptionTable();

SkillsOptions loadSkillsOptions(const YamlNode& section);

}  // namespace trolleybot::skills
