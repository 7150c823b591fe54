#pragma once
/// `trolleybot bench ...`: benchmarks made of whole missions (the
/// exploration benchmark of docs/exploration.md: strategies against the
/// paper's baselines and explore_lite, coverage-vs-time curves like the
/// paper's Fig. 7).

#include <string>
#include <vector>

namespace trolleybot::apps {

int runBenchCommand(const std::vector<std::string>& args);

}  // namespace trolleybot::apps
