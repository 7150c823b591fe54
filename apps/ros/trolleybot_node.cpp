// trolleybot_node: the mission executive on a robot over ROS 1 (docs/ros.md).
// The same trees, parameters and executive as `trolleybot run`, with
// hw::ros::RosRobot for the robot. Services (std_srvs/Trigger, private):
// start, pause, resume, abort, return_home. Writes its report (summary.json,
// the saved map, mission_state.txt, map.png) on every ending. Journals the
// mission into ~out/journal as `trolleybot run` does (nodes/journal.h); with
// ~resume a new process continues the journal's mission (docs/ros.md).

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include <unistd.h>

#include <ros/ros.h>
#include <std_srvs/Trigger.h>

#include "apps/params.h"
#include "apps/ros/mission_views.h"
#include "apps/ros/ros_params.h"
#include "apps/run_command.h"
#include "bt/loggers.h"
#include "common/archive.h"
#include "common/errors.h"
#include "common/text.h"
#include "eval/layout_eval.h"
#include "eval/segmentation_eval.h"
#include "hw/ros/ros_robot.h"
#include "nodes/executive.h"
#include "nodes/journal.h"
#include "nodes/mission_nodes.h"

#ifndef TROLLEYBOT_CONFIG_DIR
#define TROLLEYBOT_CONFIG_DIR "config"
#endif

namespace trolleybot::apps::ros {
namespace {

volatile std::sig_atomic_t g_signal = 0;
extern "C" void onSignal(int sig) { g_signal = sig; }

/// The operator's requests, from the services.
struct Requests {
  bool started = false, paused = false, aborted = false, home = false;
};

/// Events and progress lines on rosout (event times from the mission's start).
class RosoutSink : public nodes::EventSink {
 public:
  double t0 = 0.0;
  void event(double t, const std::string& what) override {
    ROS_INFO("trolleybot event t=%.2f: %s", t - t0, what.c_str());
  }
  void progress(const std::string& line) override { ROS_INFO("trolleybot: %s", line.c_str()); }
};

/// The node's journal header: the files the mission runs with and their
/// CRC-32 (a resume refuses a tree or parameter file that changed since).
constexpr const char* kRosJournalMagic = "trolleybot-ros-journal 1";
std::string journalHeader(const std::vector<std::pair<std::string, std::string>>& inputs,
                          const std::vector<std::string>& settings) {
  std::ostringstream os;
  os << kRosJournalMagic << '\n';
  for (const auto& [key, file] : inputs) {
    const std::string data = readFile(file);
    os << key << ' ' << crc32(data.data(), data.size()) << ' ' << file << '\n';
  }
  for (const std::string& s : settings) os << "setting " << s << '\n';
  return os.str();
}
/// Checks the header in `journal` against the inputs now; InputError naming
/// the header's line of the first that differs.
void checkJournalHeader(const std::string& journal, const std::vector<std::pair<std::string, std::string>>& inputs,
                        const std::vector<std::string>& settings) {
  const std::string file = journal + "/header.txt";
  if (!std::filesystem::exists(file))
    throw InputError(file, "missing: ~resume needs the journal of a mission this node started (~out)");
  std::istringstream saved(readFile(file)), now(journalHeader(inputs, settings));
  std::string a, b;
  int line = 1;
  for (; std::getline(now, b); ++line) {
    if (!std::getline(saved, a)) a = "(nothing)";
    if (a != b)
      throw InputError(sourceLocation(file, line),
                       line == 1 ? "not a trolleybot_node journal (expected '" + std::string(kRosJournalMagic) + "')"
                                 : "the mission ran with '" + a + "', now '" + b +
                                       "': a resumed mission runs with the same tree, parameters and inputs");
  }
  if (std::getline(saved, a))
    throw InputError(sourceLocation(file, line), "the mission ran with '" + a + "', which is not set now");
}

int runNode(::ros::NodeHandle& nh, ::ros::NodeHandle& pnh) {
  const std::string params_file = stringParam(pnh, "params_file", std::string(TROLLEYBOT_CONFIG_DIR) + "/params.yaml");
  const Params p = loadParams(params_file, parameterOverrides(pnh));
  const hw::ros::RosRobotOptions ro = robotOptions(pnh, p.robot);
  const std::string tree_file = stringParam(pnh, "tree", treesDir() + "/find_and_fetch.xml");
  const std::string home_file = stringParam(pnh, "home_tree", treesDir() + "/return_home.xml");
  const std::string out = stringParam(pnh, "out", "out/ros_mission");
  const bool autostart = boolParam(pnh, "autostart", false);
  const bool journal_on = boolParam(pnh, "journal", true);
  const double journal_period = doubleParam(pnh, "journal_period", 10.0);
  if (!(journal_period >= 0.5 && journal_period <= 3600.0))
    throw InputError(pnh.getNamespace() + "/journal_period", "expects seconds in [0.5, 3600]");
  nodes::MissionInputs inputs;
  const std::vector<double> dock = listParam(pnh, "dock", {0.0, 0.0, 0.0}, 3);
  inputs.dock = {dock[0], dock[1], dock[2]};
  inputs.dock_radius = doubleParam(pnh, "dock_radius", inputs.dock_radius);
  const std::vector<double> area = listParam(pnh, "area", {}, 4);
  if (!area.empty()) {
    if (!(area[2] > area[0] && area[3] > area[1]))
      throw InputError(pnh.getNamespace() + "/area", "expects [xmin, ymin, xmax, ymax] with max > min");
    inputs.area = rectanglePolygon({area[0], area[1]}, {area[2], area[3]});
  }
  nodes::ExecutiveOptions eo;
  eo.tick_rate = doubleParam(pnh, "tick_rate", eo.tick_rate);
  eo.max_sim_time = doubleParam(pnh, "max_time", 1e6);
  eo.progress_period = doubleParam(pnh, "progress", eo.progress_period);
  const std::string timing = stringParam(pnh, "timing", ro.pace == hw::ros::Pace::kLockstep ? "simulated" : "wall");
  if (timing != "simulated" && timing != "wall")
    throw InputError(pnh.getNamespace() + "/timing", "expects simulated or wall, got '" + timing + "'");
  eo.timing = timing == "wall" ? WorkTiming::kWallClock : WorkTiming::kSimulated;
  {
    std::string why;
    if (!nodes::executiveOptionTable().check(eo, &why)) throw InputError(pnh.getNamespace(), why);
  }
  // The flags of one start: taken off the parameter server once read, so
  // that the next plain start of the node does not inherit them.
  const bool resume = boolParam(pnh, "resume", false);
  const bool odometry_restarted = boolParam(pnh, "odometry_restarted", false);
  const bool force = boolParam(pnh, "force", false);
  for (const char* key : {"resume", "odometry_restarted", "force"}) pnh.deleteParam(key);
  if (odometry_restarted && !resume) throw InputError(pnh.getNamespace() + "/odometry_restarted", "goes with ~resume");
  if (resume && !journal_on)
    throw InputError(pnh.getNamespace() + "/resume", "goes with the journal on (~journal:=true): it would go stale");
  const std::string journal_dir = out + "/journal";
  const std::vector<std::pair<std::string, std::string>> journal_inputs{
      {"tree", tree_file}, {"home_tree", home_file}, {"params", params_file}};
  // What else the mission decides with: the parameter overrides and its inputs.
  std::vector<std::string> journal_settings = parameterOverrides(pnh);
  std::sort(journal_settings.begin(), journal_settings.end());
  {
    std::ostringstream os;
    os << "dock " << dock[0] << ' ' << dock[1] << ' ' << dock[2] << " radius " << inputs.dock_radius << " area";
    for (double v : area) os << ' ' << v;
    os << " max_time " << eo.max_sim_time;
    journal_settings.push_back(os.str());
  }
  std::optional<nodes::JournalSnapshot> snap;
  if (resume) {
    // The journal's mission: not ended, the same inputs, and a snapshot
    // that reads whole (or none yet: the mission starts from the beginning).
    if (std::filesystem::exists(journal_dir + "/ENDED"))
      throw InputError(journal_dir + "/ENDED", "the journal's mission has ended: nothing to resume");
    checkJournalHeader(journal_dir, journal_inputs, journal_settings);
    snap = nodes::readNewestSnapshot(journal_dir);
    removeReportKeepingJournal(out);
  } else {
    // An earlier mission's report is not overwritten unless ~force.
    prepareOutputDirectory(out, force, pnh.getNamespace() + "/out");
  }

  hw::ros::RosRobot robot(nh, p.robot, ro);
  Requests req;
  req.started = autostart;
  auto service = [&](const char* name, std::function<std::string()> act) {
    return pnh.advertiseService<std_srvs::Trigger::Request, std_srvs::Trigger::Response>(
        name, [act](std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
          const std::string refused = act();
          res.success = refused.empty();
          res.message = refused.empty() ? "ok" : refused;
          return true;
        });
  };
  bool ended = false;
  const auto s_start = service("start", [&]() -> std::string {
    if (ended) return "the mission has ended";
    if (req.started) return "already started";
    req.started = true;
    return "";
  });
  const auto s_pause = service("pause", [&]() -> std::string {
    if (ended) return "the mission has ended";
    if (!req.started) return "not started";
    if (req.paused) return "already paused";
    req.paused = true;
    return "";
  });
  const auto s_resume = service("resume", [&]() -> std::string {
    if (!req.paused) return "not paused";
    req.paused = false;
    return "";
  });
  const auto s_abort = service("abort", [&]() -> std::string {
    if (ended) return "the mission has ended";
    req.aborted = true;
    return "";
  });
  const auto s_home = service("return_home", [&]() -> std::string {
    if (ended) return "the mission has ended";
    if (!req.started) return "not started";
    req.home = true;
    return "";
  });

  MissionViews views(pnh, ro.frames.map);
  MissionStatus status;
  status.state = "waiting";
  ROS_INFO("trolleybot_node: %s pace, %s timing, tree %s, parameters %s",
           ro.pace == hw::ros::Pace::kLockstep ? "lockstep" : "realtime", timing.c_str(), tree_file.c_str(),
           params_file.c_str());
  while (::ros::ok() && !g_signal && !robot.waitForData(1.0)) {
    status.hold = "waiting for odometry on " + ro.topics.odometry;
    views.publishStatus(nullptr, status);
    ROS_INFO_THROTTLE(10, "trolleybot_node: waiting for odometry on %s", ro.topics.odometry.c_str());
  }
  // The tree is checked before the robot moves.
  nodes::MissionContext ctx(robot, p.robot, p.world_model, p.skills, inputs);
  nodes::ResumedState resumed;
  if (snap) {
    resumed = nodes::restoreMission(ctx, *snap, p.world_model);
    ArchiveReader r(snap->file("robot.bin"), snap->dir + "/robot.bin", "ros robot", 1);
    r.section("pose");
    const Pose2 odometry = r.pose("odometry pose"), corrected = r.pose("the mission's pose");
    r.end();
    if (robot.clock().now() < resumed.saved_at)
      throw InputError(snap->dir, "the robot's clock (" + fixed(robot.clock().now(), 1) +
                                      " s) is behind the snapshot's (" + fixed(resumed.saved_at, 1) +
                                      " s): a restarted simulator's clock? the mission cannot go on from it");
    if (robot.holdingTrolley() && ctx.held_trolley < 0)
      throw InputError(snap->dir,
                       "the gripper holds a load that the journal does not know of (grasped after its last "
                       "snapshot): put it down, then resume");
    if (odometry_restarted) {
      // The odometry began again where the robot stands: the first scans
      // must agree with the saved map around the journal's pose.
      ctx.localizer.beginRealignment(corrected, robot.pose());
    } else {
      // A restarted odometry taken for one that kept running would put the
      // map's correction on another frame. The robot may have moved since
      // the snapshot (up to a journal period of driving, and coasting), so
      // only the unmistakable case is refused: an odometry at its origin
      // while the journal's was far from it.
      const Pose2 now = robot.pose();
      const bool at_origin = now.position().norm() < 0.5 && std::abs(wrapAngle(now.yaw)) < 5.0 * M_PI / 180.0;
      if (at_origin && odometry.position().norm() > 3.0)
        throw InputError(pnh.getNamespace() + "/odometry_restarted",
                         "the odometry is at its origin, the journal left it " + fixed(odometry.position().norm(), 1) +
                             " m from there: it restarted; resume with ~odometry_restarted:=true");
    }
    ctx.log("resumed from the journal's snapshot " + std::to_string(snap->sequence) + " (saved at " +
            fixed(resumed.saved_at - resumed.start_time, 1) + " s of the mission)");
    ROS_INFO("trolleybot_node: resumed from %s at %.1f s of the mission", snap->dir.c_str(),
             resumed.saved_at - resumed.start_time);
  } else if (resume) {
    ROS_INFO("trolleybot_node: the journal holds no snapshot yet: the mission starts from the beginning");
  }
  std::unique_ptr<nodes::JournalWriter> journal;
  if (journal_on) {
    if (!resume)
      createJournalDirectory(out, [&](const std::string& dir) {
        writeFileAtomically(dir + "/header.txt", journalHeader(journal_inputs, journal_settings));
      });
    journal = std::make_unique<nodes::JournalWriter>(journal_dir);
  }
  bt::BehaviorTreeFactory factory;
  nodes::registerMissionNodes(factory, &ctx);
  bt::Tree tree = factory.createTreeFromFile(tree_file, "", nodes::missionBlackboard(inputs), &robot.clock());
  bt::Tree home = factory.createTreeFromFile(home_file, "", nodes::missionBlackboard(inputs), &robot.clock());
  if (!req.started) ROS_INFO("trolleybot_node: ready; call %s/start to begin", pnh.getNamespace().c_str());
  while (::ros::ok() && !g_signal && !req.started && !req.aborted) {
    robot.command({});
    robot.step();
    for (const std::string& n : robot.takeNotices()) ctx.log(n);
    status.hold = "not started (call start)";
    views.publishStatus(nullptr, status);
  }
  bt::FileLogger2 btlog(tree, out + "/mission.btlog");
  RosoutSink sink;
  sink.t0 = robot.clock().now();
  eo.sink = &sink;
  eo.stop_requested = [&] { return req.aborted || g_signal != 0 || !::ros::ok(); };
  eo.hold = [&]() -> std::string {
    if (req.paused) return "paused by the operator";
    return robot.holdReason();
  };
  eo.return_home = [&] { return req.home; };
  eo.home_tree = &home;
  if (snap) {
    eo.mission_start = resumed.start_time;
    eo.carried = resumed.tally;
  }
  // The journal: a snapshot every journal_period of the robot's clock,
  // between layout updates; the writer's thread writes it.
  double next_snapshot = robot.clock().now() + journal_period;
  // The kill-and-resume test's hook (as `trolleybot run`'s): SIGKILL once the
  // mission's time passes TROLLEYBOT_KILL_AT and its newest snapshot is on the disk.
  const double kill_at = killAtFromEnvironment();
  const double mission_start = snap ? resumed.start_time : sink.t0;
  if (journal)
    eo.checkpoint = [&](const std::function<nodes::MissionTally()>& tally) {
      const double now = robot.clock().now();
      if (kill_at >= 0.0 && now - mission_start >= kill_at) {
        journal->flush();
        ::kill(::getpid(), SIGKILL);
      }
      if (now < next_snapshot || ctx.mapper.layoutPending()) return;
      next_snapshot = now + journal_period;
      nodes::SnapshotFiles files = nodes::missionSnapshot(ctx, tally());
      ArchiveWriter w("ros robot", 1);
      w.section("pose");
      w.pose(robot.pose());
      w.pose(ctx.localizer.correct(robot.pose()));
      files.push_back({"robot.bin", w.finish()});
      journal->submit(std::move(files), now);
    };
  std::vector<double> latency_ms;
  int last_scans = 0;
  long periods = 0;
  nodes::Executive exec(ctx, tree, eo);
  const auto on_period = [&](const nodes::MissionContext& c) {
    ++periods;
    for (const std::string& n : robot.takeNotices()) ctx.log(n);
    const world_model::HybridMap& map = c.mapper.map();
    if (map.scans != last_scans) {
      last_scans = map.scans;
      // The first command computed with this scan's map went out in this period's act.
      if (ro.pace == hw::ros::Pace::kRealtime) latency_ms.push_back(1000.0 * (robot.lastCommandTime() - map.stamp));
    }
    const std::string hold = req.paused ? "paused by the operator" : robot.holdReason();
    status.state = !hold.empty() ? (req.paused ? "paused" : "holding") : req.home ? "returning" : "running";
    status.hold = hold;
    status.periods = periods;
    status.overruns = robot.stats().overruns;
    status.clouds = robot.stats().clouds;
    status.jumps = robot.stats().jumps;
    status.holds = robot.stats().holds;
    long dropped = 0;
    for (const auto& [k, n] : robot.stats().dropped) dropped += n;
    status.dropped = dropped;
    views.publish(c, status, c.now);
  };
  nodes::MissionResult r;
  if (req.started && !req.aborted) {
    r = exec.run(on_period);
  } else {
    r.outcome = "aborted";
    r.reason = "aborted before it started";
  }
  ended = true;
  robot.command({});
  btlog.flush();
  std::string journal_error;
  // Stopped, not ended: the process was told to stop (a shutdown, Ctrl-C)
  // before the mission ended, or the re-alignment failed; then the journal
  // stays open to be resumed. The operator's abort ends the mission.
  const bool stopped =
      (r.outcome == "aborted" && !req.aborted && req.started) || ctx.localizer.stats().realign == "failed";
  if (journal) {
    try {
      journal->flush();
    } catch (const InputError& e) {
      journal_error = e.what();
      ROS_WARN("trolleybot_node: the journal: %s", e.what());
    }
    if (!stopped)
      writeFileAtomically(journal_dir + "/ENDED", r.outcome + "\n");
    else
      ROS_INFO("trolleybot_node: the journal stays open: ~resume:=true continues the mission");
  }
  // The operator's abort with a trolley in the gripper puts it down where the
  // robot stands (a stop to be resumed keeps it).
  std::string put_down;
  if (r.outcome == "aborted" && req.aborted && robot.holdingTrolley()) {
    const bool ok = robot.release();
    char buf[160];
    std::snprintf(buf, sizeof buf, "aborted holding trolley %d: %s at (%.2f, %.2f)", ctx.held_trolley,
                  ok ? "put down" : "the release failed", robot.pose().x, robot.pose().y);
    put_down = buf;
    ctx.log(put_down);
  }
  for (const std::string& n : robot.takeNotices()) ctx.log(n);

  int seen = 0, collected = 0;
  for (const auto& k : ctx.trolleys.trolleys()) {
    ++seen;
    collected += k.state == skills::KnownTrolley::State::kCollected;
  }
  {
    std::ofstream js(out + "/summary.json");
    js << "{\n  \"outcome\": " << jsonString(r.outcome) << ",\n  \"reason\": " << jsonString(r.reason) << ",\n";
    js << "  \"put_down\": " << jsonString(put_down) << ",\n";
    js << "  \"tree\": " << jsonString(tree_file)
       << ",\n  \"pace\": " << jsonString(ro.pace == hw::ros::Pace::kLockstep ? "lockstep" : "realtime") << ",\n";
    js << "  \"sim_time_s\": " << r.sim_time << ",\n  \"wall_time_s\": " << r.wall_time << ",\n";
    js << "  \"resumed_from_s\": " << (snap ? resumed.saved_at - resumed.start_time : -1.0) << ",\n";
    const nodes::JournalWriter::Stats jst = journal ? journal->stats() : nodes::JournalWriter::Stats{};
    js << "  \"journal\": {\"on\": " << (journal ? "true" : "false") << ", \"snapshots\": " << jst.written
       << ", \"deltas\": " << jst.deltas
       << ", \"error\": " << jsonString(journal_error.empty() ? jst.error : journal_error) << "},\n";
    js << "  \"pose\": [" << robot.pose().x << ", " << robot.pose().y << ", " << robot.pose().yaw << "],\n";
    js << "  \"distance_m\": " << r.distance << ",\n  \"scans\": " << r.scans << ",\n  \"ticks\": " << r.ticks << ",\n";
    js << "  \"trolleys_seen\": " << seen << ",\n  \"trolleys_collected\": " << collected << ",\n";
    js << "  \"holds\": " << r.holds << ",\n  \"held_s\": " << r.held_s << ",\n";
    js << "  \"safety_stops\": " << r.safety_stops << ",\n";
    js << "  \"map_cells_forgotten\": " << ctx.mapper.forgottenCells() << ",\n";
    js << "  \"period_ms\": {\"median\": " << eval::percentile(r.times.period, 0.5)
       << ", \"p99\": " << eval::percentile(r.times.period, 0.99)
       << ", \"max\": " << eval::percentile(r.times.period, 1.0) << ", \"count\": " << r.times.period.size() << "},\n";
    js << "  \"overruns\": " << robot.stats().overruns << ",\n";
    // Realtime: the wall time from one period's start to the next (nominally 1 / control_rate).
    const std::vector<double>& pw = robot.stats().period_wall_ms;
    js << "  \"period_wall_ms\": {\"median\": " << eval::percentile(pw, 0.5)
       << ", \"p99\": " << eval::percentile(pw, 0.99) << ", \"max\": " << eval::percentile(pw, 1.0)
       << ", \"count\": " << pw.size() << "},\n";
    js << "  \"cloud_to_command_ms\": {\"median\": " << eval::percentile(latency_ms, 0.5)
       << ", \"p99\": " << eval::percentile(latency_ms, 0.99) << ", \"max\": " << eval::percentile(latency_ms, 1.0)
       << ", \"count\": " << latency_ms.size() << "},\n";
    js << "  \"clouds\": " << robot.stats().clouds << ",\n  \"odometry\": " << robot.stats().odometry << ",\n";
    js << "  \"dock_markers\": " << robot.stats().dock_sightings << ",\n";
    js << "  \"localization\": {" << localizationJsonFields(ctx.localizer, p.world_model.localization.enabled)
       << "},\n";
    js << "  \"odometry_jumps\": " << robot.stats().jumps
       << ",\n  \"cloud_layout\": " << jsonString(robot.stats().layout) << ",\n  \"dropped\": {";
    bool first = true;
    for (const auto& [k, n] : robot.stats().dropped) {
      js << (first ? "" : ", ") << jsonString(k) << ": " << n;
      first = false;
    }
    js << "},\n  \"events\": [\n";
    for (size_t i = 0; i < ctx.events.size(); ++i)
      js << "    {\"t\": " << ctx.events[i].t - ctx.start_time << ", \"what\": " << jsonString(ctx.events[i].what)
         << "}" << (i + 1 < ctx.events.size() ? "," : "") << "\n";
    js << "  ]\n}\n";
  }
  ctx.mapper.save(out + "/map");
  writeMissionState(out + "/mission_state.txt", ctx);
  if (ctx.mapper.map().band.width > 0)  // no ground truth on a robot: the map alone
    eval::writeHybridMapPng(ctx.mapper.map(), "the hybrid map over ROS: " + r.outcome, out + "/map.png");
  status.state = "ended";
  status.outcome = r.outcome;
  status.hold.clear();
  views.publish(ctx, status, ctx.now, true);
  ROS_INFO("trolleybot_node: %s%s%s; %d/%d trolleys collected; wrote %s/summary.json, map/, mission_state.txt, map.png",
           r.outcome.c_str(), r.reason.empty() ? "" : " — ", r.reason.c_str(), collected, seen, out.c_str());
  // Stay up (the status and map stay latched) until shut down, unless asked to exit.
  if (!boolParam(pnh, "exit_on_end", true))
    while (::ros::ok() && !g_signal) {
      robot.command({});
      robot.step();
    }
  return r.outcome == "complete" || r.outcome == "returned_home" ? 0 : r.outcome == "aborted" ? 130 : 1;
}

}  // namespace
}  // namespace trolleybot::apps::ros

int main(int argc, char** argv) {
  ::ros::init(argc, argv, "trolleybot_node", ::ros::init_options::NoSigintHandler);
  std::signal(SIGINT, trolleybot::apps::ros::onSignal);
  std::signal(SIGTERM, trolleybot::apps::ros::onSignal);
  ::ros::NodeHandle nh, pnh("~");
  int rc = 1;
  try {
    rc = trolleybot::apps::ros::runNode(nh, pnh);
  } catch (const trolleybot::InputError& e) {
    ROS_FATAL("trolleybot_node: %s", e.what());
    std::fprintf(stderr, "trolleybot_node: %s\n", e.what());
    rc = 2;
  } catch (const std::exception& e) {
    ROS_FATAL("trolleybot_node: %s", e.what());
    std::fprintf(stderr, "trolleybot_node: %s\n", e.what());
    rc = 1;
  }
  ::ros::shutdown();
  return rc;
}
