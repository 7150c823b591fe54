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

/// The files and folders of a mission's report in its output directory
/// (the journal among them).
extern const char* const kReportFiles[8];

/// The kill-and-resume tests' hook: TROLLEYBOT_KILL_AT=T makes a mission
/// SIGKILL itself at T s of mission time once its newest snapshot is on the
/// disk. -1 when unset; InputError naming the variable when it is not a
/// time.
double killAtFromEnvironment();

/// Makes `out` ready for a mission's report: created if need be; one that
/// holds an earlier report is refused (InputError on `flag`, naming the file
/// found) unless `force`, which removes that report's files first.
void prepareOutputDirectory(const std::string& out, bool force, const std::string& flag);

/// The mission's trolleys and the frontiers given up, as text
/// (mission_state.txt: for a later look, and for resuming).
void writeMissionState(const std::string& file, const nodes::MissionContext& ctx);

}  // namespace trolleybot::apps
