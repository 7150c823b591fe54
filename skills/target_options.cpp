#include "skills/target_options.h"

#include "common/yaml_node.h"

namespace trolleybot::skills {

bool TargetOptions::isValid(std::string* why) const {
  if (!(lambda2 > 0.0 && lambda2 < 1.0)) {
    if (why) *why = "lambda2 must be in (0, 1)";
    return false;
  }
  if (!(frontier_split_length > 0.0)) {
    if (why) *why = "frontier_split_length must be positive";
    return false;
  }
  return true;
}

SkillsOptions loadSkillsOptions(const YamlNode& section) {
  SkillsOptions o;
  section.allowOnly({"targets"});
  if (auto n = section.find("targets")) {
    n->allowOnly({"lambda2", "frontier_split_length"});
    readDouble(*n, "lambda2", o.targets.lambda2, 0.01, 0.99);
    readDouble(*n, "frontier_split_length", o.targets.frontier_split_length, 0.1, 100.0);
  }
  return o;
}

}  // namespace trolleybot::skills
