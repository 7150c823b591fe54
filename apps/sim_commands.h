#pragma once
/// `trolleybot sim ...` and `trolleybot demo`: the simulator from the command line.

#include <string>
#include <vector>

namespace trolleybot::apps {

/// Returns the process exit code; errors are printed to stderr.
int runSimCommand(const std::vector<std::string>& args);
int runDemo(const std::vector<std::string>& args);

}  // namespace trolleybot::apps
