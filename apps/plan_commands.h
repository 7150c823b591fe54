#pragma once
/// `trolleybot plan`: one path on a world's ground-truth obstacles.

#include <string>
#include <vector>

namespace trolleybot::apps {

int runPlanCommand(const std::vector<std::string>& args);

}  // namespace trolleybot::apps
