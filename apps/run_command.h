#pragma once
/// `trolleybot run`: the find-and-fetch mission in the built-in simulator,
/// with its report (summary.json, coverage, pictures, the BT log, the saved map).

#include <functional>
#include <string>
#include <vector>

namespace trolleybot::nodes {
class MissionContext;
class Localizer;
}  // namespace trolleybot::nodes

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

/// A resumed mission's `out`: the report files of the run before (if it
/// wrote any) make way; the journal stays.
void removeReportKeepingJournal(const std::string& out);

/// Creates the journal directory `out`/journal whole: `write_header` fills
/// a temporary directory (its header), which is then renamed into place
/// and `out` synced, so that a journal without its header is never seen.
void createJournalDirectory(const std::string& out, const std::function<void(const std::string& dir)>& write_header);

/// Makes `out` ready for a mission's report: created if need be; one that
/// holds an earlier report is refused (InputError on `flag`, naming the file
/// found) unless `force`, which removes that report's files first.
void prepareOutputDirectory(const std::string& out, bool force, const std::string& flag);

/// The scan-to-map matching's counts as the fields of a JSON object
/// (`"enabled": …, "matches": …, …`, no braces): summary.json's
/// "localization" in the simulator and over ROS.
std::string localizationJsonFields(const nodes::Localizer& localizer, bool enabled);

/// The mission's trolleys and the frontiers given up, as text
/// (mission_state.txt: for a later look, and for resuming).
void writeMissionState(const std::string& file, const nodes::MissionContext& ctx);

}  // namespace trolleybot::apps
