#pragma once
/// `trolleybot run`: the find-and-fetch mission in the built-in simulator,
/// with its report (summary.json, coverage, pictures, the BT log, the saved map).

#include <string>
#include <vector>

namespace trolleybot::nodes {
class MissionContext;
}

namespace trolleybot::apps {

int runMission(const std::vector<std::string>& args);

/// The folder of the shipped trees (trees/ of the source tree, or
/// $TROLLEYBOT_TREES).
std::string treesDir();

/// The mission's trolleys and the frontiers given up, as text
/// (mission_state.txt: for a later look, and for resuming).
void writeMissionState(const std::string& file, const nodes::MissionContext& ctx);

}  // namespace trolleybot::apps
