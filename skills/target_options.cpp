#include "skills/target_options.h"

#include "common/yaml_node.h"

namespace trolleybot::skills {

namespace {
const OptionTable<TargetOptions>& targetOptionTable() {
  using O = TargetOptions;
  static const auto t =
      OptionTable<O>()
          .number("lambda2", &O::lambda2, 0.01, 0.99, "", "λ2: viewpoint at λ2·min(d_range, |c r|) from a proposal")
          .number("frontier_split_length", &O::frontier_split_length, 0.1, 100.0, "m",
                  "frontier segments longer than this are split");
  return t;
}
}  // namespace

const OptionTable<SkillsOptions>& skillsOptionTable() {
  static const auto t = OptionTable<SkillsOptions>().section<TargetOptions>(
      "targets", [](SkillsOptions& o) -> TargetOptions& { return o.targets; }, targetOptionTable(), "Sec. IV-A");
  return t;
}

bool TargetOptions::isValid(std::string* why) const { return targetOptionTable().check(*this, why); }

SkillsOptions loadSkillsOptions(const YamlNode& section) {
  SkillsOptions o;
  skillsOptionTable().read(section, &o);
  return o;
}

}  // namespace trolleybot::skills
