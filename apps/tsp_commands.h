#pragma once
/// `trolleybot tsp ...`: the TSP-PC (sequential ordering) solver on TSPLIB SOP files.

#include <string>
#include <vector>

namespace trolleybot::apps {

int runTspCommand(const std::vector<std::string>& args);

}  // namespace trolleybot::apps
