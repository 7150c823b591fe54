#include "apps/params.h"

#include <cstdlib>

#include "common/yaml_node.h"

namespace trolleybot::apps {

Params loadParams(const std::string& path, const std::vector<std::string>& overrides) {
  YamlNode root = YamlNode::loadFile(path);
  if (!root.isMap()) root.fail("a parameter file must be a mapping");
  for (const auto& o : overrides) {
    const size_t eq = o.find('=');
    if (eq == std::string::npos || eq == 0) throw InputError("--set " + o, "expected section.key=value");
    root.setPath(o.substr(0, eq), o.substr(eq + 1), "--set " + o);
  }
  root.allowOnly({"world_model", "skills", "sim"});
  Params p;
  if (auto n = root.find("world_model")) p.world_model = world_model::loadWorldModelOptions(*n);
  if (auto n = root.find("skills")) p.skills = skills::loadSkillsOptions(*n);
  if (auto n = root.find("sim")) p.sim = hw::sim::loadSimOptions(*n);
  return p;
}

std::string defaultParamsPath() {
  if (const char* env = std::getenv("TROLLEYBOT_PARAMS")) return env;
  return std::string(TROLLEYBOT_CONFIG_DIR) + "/params.yaml";
}

}  // namespace trolleybot::apps
