#pragma once
/// `trolleybot bt ...`: run any BehaviorTree.CPP v4 tree made of the built-in
/// nodes on a simulated clock, and print the node palette.

#include <string>
#include <vector>

namespace trolleybot::apps {

int runBtCommand(const std::vector<std::string>& args);

}  // namespace trolleybot::apps
