#pragma once
/// `trolleybot eval ...`: measurements against the simulator's ground truth.

#include <string>
#include <vector>

namespace trolleybot::apps {

int runEvalCommand(const std::vector<std::string>& args);

}  // namespace trolleybot::apps
