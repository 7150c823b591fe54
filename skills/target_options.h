#pragma once
/// Options of target generation (paper Sec. IV-A), filled from the `skills`
/// section of params.yaml.

#include <string>

#include "common/option_table.h"

namespace trolleybot::skills {

struct TargetOptions {
  double lambda2 = 0.8;                ///< λ2 of Eq. 6: viewpoint distance factor
  double frontier_split_length = 2.0;  ///< [m] frontier segments longer than this are halved
  bool isValid(std::string* why) const;
};

struct SkillsOptions {
  TargetOptions targets;
};

const OptionTable<SkillsOptions>& skillsOptionTable();

SkillsOptions loadSkillsOptions(const YamlNode& section);

}  // namespace trolleybot::skills
