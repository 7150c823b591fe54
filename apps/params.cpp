#include "apps/params.h"

#include <optional>

#include <sstream>

#include "common/yaml_node.h"

namespace trolleybot::apps {

void writeDefaultParams(std::ostream& os) {
  os << "# trolleybot parameters. Defaults follow the paper (Gao et al., Table I and\n"
        "# Sec. V); every key is checked on load: an unknown key or an out-of-range\n"
        "# value stops the program with the file, line and key. Override one value per\n"
        "# run with `--set section.key=value` (e.g. --set world_model.wall_separator.lambda1=0.85).\n"
        "# Written by `trolleybot params` from the options' declarations; edit a copy\n"
        "# and pass it with --params FILE.\n\n";
  const Params defaults;
  os << "robot:                         # the robot's geometry, limits and mounts (simulator, planners, controller)\n";
  robotOptionTable().write(defaults.robot, os, 2);
  os << "\nworld_model:\n";
  world_model::worldModelOptionTable().write(defaults.world_model, os, 2);
  os << "\nskills:\n";
  skills::skillsOptionTable().write(defaults.skills, os, 2);
  os << "\nsim:\n";
  hw::sim::simOptionTable().write(defaults.sim, os, 2);
}

namespace {

Params parseParams(const YamlNode& root) {
  if (!root.isMap()) root.fail("a parameter file must be a mapping");
  root.allowOnly({"robot", "world_model", "skills", "sim"});
  Params p;
  if (auto n = root.find("robot")) p.robot = loadRobotModel(*n);
  if (auto n = root.find("world_model")) p.world_model = world_model::loadWorldModelOptions(*n);
  if (auto n = root.find("skills")) p.skills = skills::loadSkillsOptions(*n);
  if (auto n = root.find("sim")) p.sim = hw::sim::loadSimOptions(*n);
  p.sim.robot = p.robot;
  return p;
}

YamlNode builtInParams() {
  std::ostringstream text;
  writeDefaultParams(text);
  return YamlNode::loadString(text.str(), "<built-in parameters>");
}

/// Every leaf of `file` written over `base` (same key paths).
void overlay(const YamlNode& file, const std::string& prefix, YamlNode* base) {
  for (const std::string& key : file.keys()) {
    const YamlNode leaf = file[key];
    const std::string path = prefix.empty() ? key : prefix + "." + key;
    if (leaf.isMap())
      overlay(leaf, path, base);
    else
      base->setPath(path, leaf.dump(), leaf.where());
  }
}

}  // namespace

namespace {
Params withOverrides(const std::optional<YamlNode>& file, const std::vector<std::string>& overrides) {
  YamlNode root = builtInParams();
  if (file) {
    // A file may give only some keys (config/fast.yaml): it is checked on
    // its own first (its errors name its lines), then written over the
    // built-in parameters, so that --set reaches every key, not only the
    // file's.
    parseParams(*file);
    overlay(*file, "", &root);
  }
  for (const auto& o : overrides) {
    const size_t eq = o.find('=');
    if (eq == std::string::npos || eq == 0) throw InputError("--set " + o, "expected section.key=value");
    root.setPath(o.substr(0, eq), o.substr(eq + 1), "--set " + o);
  }
  return parseParams(root);
}
}  // namespace

Params loadParams(const std::string& path, const std::vector<std::string>& overrides) {
  return withOverrides(path.empty() ? std::nullopt : std::optional<YamlNode>(YamlNode::loadFile(path)), overrides);
}

Params parseParamsText(const std::string& text, const std::string& source, const std::vector<std::string>& overrides) {
  return withOverrides(YamlNode::loadString(text, source), overrides);
}

}  // namespace trolleybot::apps
