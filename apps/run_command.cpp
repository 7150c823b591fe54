#include "apps/run_command.h"

#include <unistd.h>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include "apps/cli_args.h"
#include "apps/params.h"
#include "apps/trolley_fates.h"
#include "bt/loggers.h"
#include "common/text.h"
#include "eval/exploration_eval.h"
#include "eval/layout_eval.h"
#include "eval/segmentation_eval.h"
#include "hw/sim/reachability.h"
#include "hw/sim/render.h"
#include "hw/sim/simulator.h"
#include "hw/sim/world_io.h"
#include "nodes/executive.h"
#include "nodes/journal.h"
#include "nodes/mission_nodes.h"

#ifndef TROLLEYBOT_TREES_DIR
#define TROLLEYBOT_TREES_DIR "trees"
#endif

namespace trolleybot::apps {

std::string treesDir() {
  if (const char* env = std::getenv("TROLLEYBOT_TREES")) return env;
  return TROLLEYBOT_TREES_DIR;
}

namespace {

/// Set by SIGINT / SIGTERM: the mission ends as `aborted`, its report written.
volatile std::sig_atomic_t g_stop_signal = 0;
extern "C" void onStopSignal(int sig) { g_stop_signal = sig; }

std::string formatBox(const Vec2& lo, const Vec2& hi) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%.1f,%.1f,%.1f,%.1f", lo.x(), lo.y(), hi.x(), hi.y());
  return buf;
}

/// The terminal and, with --trace FILE, a file: progress lines on standard
/// output; events and traces in the trace file (as they happen).
class TerminalSink : public nodes::EventSink {
 public:
  explicit TerminalSink(std::FILE* trace) : trace_(trace) {}
  void event(double t, const std::string& what) override {
    if (trace_) std::fprintf(trace_, "event t=%.2f %s\n", t, what.c_str());
  }
  void progress(const std::string& line) override {
    std::printf("  %s\n", line.c_str());
    std::fflush(stdout);
  }
  bool tracing() const override { return trace_ != nullptr; }
  void trace(const std::string& line) override {
    if (trace_) std::fprintf(trace_, "%s\n", line.c_str());
  }

 private:
  std::FILE* trace_;
};

double maxOf(const std::vector<double>& v) { return v.empty() ? 0.0 : *std::max_element(v.begin(), v.end()); }

/// The exploration area: --area, else the world's bounds (an SDF house with
/// an open outside door would otherwise be explored into the street).
Polygon2 explorationArea(const CliArgs& a, const hw::sim::World& world) {
  Vec2 lo = world.bounds_min, hi = world.bounds_max;
  if (a.has("--area")) {
    const std::string text = a.get("--area");
    double v[4];
    char tail = 0;
    if (std::sscanf(text.c_str(), "%lf,%lf,%lf,%lf%c", &v[0], &v[1], &v[2], &v[3], &tail) != 4 ||
        !std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2]) || !std::isfinite(v[3]) ||
        !(v[2] > v[0]) || !(v[3] > v[1]))
      throw InputError("--area", "expects XMIN,YMIN,XMAX,YMAX with XMAX > XMIN and YMAX > YMIN, got '" + text + "'");
    lo = {v[0], v[1]};
    hi = {v[2], v[3]};
    if (hi.x() <= world.bounds_min.x() || lo.x() >= world.bounds_max.x() || hi.y() <= world.bounds_min.y() ||
        lo.y() >= world.bounds_max.y())
      throw InputError("--area", "the box '" + text + "' misses the world, whose bounds are " +
                                     formatBox(world.bounds_min, world.bounds_max));
  }
  return rectanglePolygon(lo, hi);
}

/// What became of every trolley: the world's, matched to the mission's.
std::vector<TrolleyFate> fatesOf(const hw::sim::World& world, const hw::sim::Simulator& sim,
                                 const nodes::MissionContext& ctx, const hw::sim::Fetchability& fetchable,
                                 const hw::sim::BaseOptions& base, const nodes::MissionResult& r) {
  FateInputs in;
  const hw::sim::FaultCounts& faults = sim.faultCounts();
  // Where the trolleys someone moved were left (left_index: each one's place
  // in left_at, or -1), and whether the base could fetch them there.
  std::vector<int> left_index(world.trolleys.size(), -1);
  std::vector<Pose2> left_at;
  for (const hw::sim::FaultCounts::Move& m : faults.moves) {
    const size_t i = static_cast<size_t>(m.trolley);
    if (i < left_index.size() && left_index[i] < 0 && !sim.trolleys()[i].collected) {
      left_index[i] = static_cast<int>(left_at.size());
      left_at.push_back(sim.trolleys()[i].pose);
    }
  }
  const std::vector<bool> fetchable_left = hw::sim::fetchableAt(world, base, left_at);
  for (size_t i = 0; i < world.trolleys.size(); ++i) {
    WorldTrolley w;
    w.start = world.trolleys[i].pose;
    w.now = sim.trolleys()[i].pose;
    w.collected = sim.trolleys()[i].collected;
    w.fetchable = i < fetchable.trolleys.size() && fetchable.trolleys[i];
    if (left_index[i] >= 0) w.fetchable_where_left = fetchable_left[static_cast<size_t>(left_index[i])];
    const std::vector<int>& cut = faults.trolleys_cut_off;
    w.cut_off = std::find(cut.begin(), cut.end(), static_cast<int>(i)) != cut.end();
    for (const hw::sim::FaultCounts::Move& m : faults.moves)
      if (m.trolley == static_cast<int>(i)) w.moves.push_back({m.t, m.to});
    in.world.push_back(std::move(w));
  }
  in.mission = ctx.trolleys.trolleys();
  in.dock = sim.world().dock.pose;
  in.dock_radius = sim.world().dock.radius;
  in.dock_reachable = fetchable.dock;
  in.door_closed_at = faults.door_closed_at;
  in.outcome = r.outcome;
  return trolleyFates(in);
}

/// A mission continued from its journal (run --resume).
struct Resume {
  std::string dir;                                 ///< the mission's directory
  std::optional<nodes::JournalSnapshot> snapshot;  ///< none: the journal has only its header
  /// The odometry restarted with the process (a robot's): it reports the
  /// origin where the robot stands, and the first scans re-align it.
  bool odometry_restarted = false;
};

constexpr const char* kHeaderMagic = "trolleybot-journal 1";
constexpr uint32_t kRunVersion = 1;

/// "@journal/" in a header stands for the journal's own directory (the
/// parameter file's copy), so that a mission's directory may be moved.
constexpr const char* kJournalRef = "@journal/";

/// The journal's header: the mission's arguments, one per line ("arg
/// VALUE"), with the paths made absolute and the parameter file copied
/// beside it; then a "check PATH CRC32" line for each input file (the world,
/// the tree, the parameters' copy), so that a resume refuses inputs that
/// changed since the mission started.
void writeJournalHeader(const std::string& journal, const std::vector<std::string>& args,
                        const std::string& params_file, double max_sim_time) {
  namespace fs = std::filesystem;
  std::ostringstream os;
  std::vector<std::pair<std::string, std::string>> checks;  // (as written, on the disk)
  os << kHeaderMagic << '\n';
  bool has_limit = false;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& k = args[i];
    // Not the mission's: where it writes, and the trace file (a resumed run
    // would write it anew over the first run's).
    if (k == "--out" || k == "--resume" || k == "--trace") {
      ++i;
      continue;
    }
    if (k == "--force" || k == "--fresh" || k == "--quiet" || k == "--odometry-restarted") continue;
    if ((k == "--config" || k == "--params") && i + 1 < args.size()) {
      ++i;
      if (!args[i].empty()) {
        const std::string copy = (fs::path(journal) / "params.yaml").string();
        writeFileAtomically(copy, readFile(params_file));
        os << "arg --config\narg " << kJournalRef << "params.yaml\n";
        checks.push_back({std::string(kJournalRef) + "params.yaml", copy});
      }
      continue;
    }
    os << "arg " << k << '\n';
    if ((k == "--tree" || k == "--world") && i + 1 < args.size()) {
      ++i;
      const bool file = fs::is_regular_file(args[i]);
      const std::string value = file ? fs::absolute(args[i]).string() : args[i];
      os << "arg " << value << '\n';
      if (file) checks.push_back({value, value});
    }
    has_limit = has_limit || k == "--max-sim-time";
  }
  if (!has_limit) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", max_sim_time);
    os << "arg --max-sim-time\narg " << buf << '\n';
  }
  for (const auto& [name, path] : checks) {
    const std::string data = readFile(path);
    os << "check " << name << ' ' << crc32(data.data(), data.size()) << '\n';
  }
  os << "end\n";
  writeFileAtomically((fs::path(journal) / "header.txt").string(), os.str());
}

/// The arguments a journal's header holds ("@journal/" resolved); InputError
/// naming its line, also when an input file it checks has changed or gone.
std::vector<std::string> readJournalHeader(const std::string& journal, bool check_inputs) {
  namespace fs = std::filesystem;
  const std::string file = journal + "/header.txt";
  std::istringstream is(readFile(file));
  std::string line;
  int n = 0;
  std::vector<std::string> args;
  const std::string ref = kJournalRef;
  auto resolve = [&](const std::string& v) {
    return v.compare(0, ref.size(), ref) == 0 ? (fs::absolute(journal) / v.substr(ref.size())).string() : v;
  };
  if (!std::getline(is, line) || line != kHeaderMagic)
    throw InputError(sourceLocation(file, 1),
                     "not a trolleybot journal header (expected '" + std::string(kHeaderMagic) + "')");
  ++n;
  for (;;) {
    if (!std::getline(is, line)) throw InputError(sourceLocation(file, n + 1), "truncated: no 'end' line");
    ++n;
    if (line == "end") break;
    if (line.compare(0, 6, "check ") == 0) {
      const size_t sp = line.rfind(' ');
      const std::string path = resolve(line.substr(6, sp - 6));
      char* end = nullptr;
      const unsigned long crc = std::strtoul(line.c_str() + sp + 1, &end, 10);
      if (sp <= 6 || *end != '\0') throw InputError(sourceLocation(file, n), "expected 'check PATH CRC32'");
      if (!check_inputs) continue;
      if (!fs::is_regular_file(path))
        throw InputError(sourceLocation(file, n), "the mission's input " + path + " is gone");
      const std::string data = readFile(path);
      if (crc32(data.data(), data.size()) != crc)
        throw InputError(sourceLocation(file, n),
                         "the mission's input " + path +
                             " changed since the mission started: a resume needs its inputs as they were "
                             "(--fresh starts the mission anew with them as they are)");
      continue;
    }
    if (line.compare(0, 4, "arg ") != 0)
      throw InputError(sourceLocation(file, n),
                       "expected 'arg VALUE', 'check PATH CRC32' or 'end', got '" + line + "'");
    args.push_back(resolve(line.substr(4)));
  }
  std::string rest;
  if (std::getline(is, rest)) throw InputError(sourceLocation(file, n + 1), "text after the 'end' line");
  return args;
}

int run(const CliArgs& a, const std::vector<std::string>& raw_args, const Resume* resume) {
  const std::string params_file = a.has("--config") ? a.get("--config") : a.get("--params");
  const Params p = loadParams(params_file, a.all("--set"));
  // A world file by its absolute path (the journal's simulator state names its world).
  std::string spec = a.get("--world", "gen:office?seed=1&trolleys=4");
  if (std::filesystem::is_regular_file(spec)) spec = std::filesystem::absolute(spec).string();
  const std::string tree_file = a.get("--tree", treesDir() + "/find_and_fetch.xml");
  const std::string out = a.get("--out", "out/mission");
  const uint64_t seed = static_cast<uint64_t>(a.getInt("--seed", 1, 0, 1 << 30));
  // The defaults and ranges are ExecutiveOptions' and its table's.
  nodes::ExecutiveOptions eo;
  constexpr double kAny = 1e300;
  eo.tick_rate = a.getDouble("--tick-rate", eo.tick_rate, -kAny, kAny);
  eo.progress_period = a.flag("--quiet") ? 0.0 : a.getDouble("--progress", eo.progress_period, -kAny, kAny);

  const hw::sim::World world = hw::sim::loadWorld(spec);
  hw::sim::Simulator sim(world, p.sim, seed);
  const bool journal_on = !a.flag("--no-journal");
  nodes::JournalOptions journal_options;
  if (a.flag("--journal-whole")) journal_options.max_chain = 0;  // every file whole (to compare)
  const double journal_period = a.getDouble("--journal-period", 10.0, 0.5, 3600.0);
  // The default time limit fits the world: kSecondsPerSquareMetre of the
  // reachable floor (the terminal needs about 1.2 s/m² when it goes well),
  // at least kMinTimeLimit.
  constexpr double kSecondsPerSquareMetre = 2.0, kMinTimeLimit = 1800.0;
  const double default_limit =
      std::max(kMinTimeLimit, std::ceil(kSecondsPerSquareMetre * sim.coverage().reachableArea() / 100.0) * 100.0);
  eo.max_sim_time = a.getDouble("--max-sim-time", default_limit, -kAny, kAny);
  {
    std::string why;
    if (!nodes::executiveOptionTable().check(eo, &why)) {
      // The table's keys are the flags' names: tick_rate is --tick-rate.
      const std::string key = why.substr(0, why.find(' '));
      std::string flag = "--" + key;
      std::replace(flag.begin(), flag.end(), '_', '-');
      if (flag == "--progress-period") flag = "--progress";
      throw InputError(flag, why);
    }
  }
  nodes::MissionInputs inputs;
  inputs.dock = world.dock.pose;
  inputs.dock_radius = world.dock.radius;
  inputs.area = explorationArea(a, world);
  nodes::MissionContext ctx(sim, p.robot, p.world_model, p.skills, inputs);
  // A resumed mission: the simulator, the map and the mission as the newest snapshot has them.
  nodes::ResumedState resumed;
  const nodes::JournalSnapshot* snap = resume && resume->snapshot ? &*resume->snapshot : nullptr;
  if (snap) {
    {
      ArchiveReader r(snap->file("sim.bin"), snap->dir + "/sim.bin", "simulator", 1);
      sim.loadState(r);
      r.end();
    }
    resumed = nodes::restoreMission(ctx, *snap, p.world_model);
    if (std::abs(resumed.saved_at - sim.clock().now()) > 1e-6 || std::abs(resumed.saved_at - snap->stamp) > 1e-6)
      throw InputError(snap->dir, "the mission's state, the simulator's and CURRENT's stamp disagree on the time");
    if (resume->odometry_restarted) {
      // Where the mission last had the robot (the journal's pose), and the
      // restarted odometry's origin there: the first scans must agree.
      const Pose2 prior = ctx.localizer.correct(sim.pose());
      sim.restartOdometry();
      ctx.localizer.beginRealignment(prior, sim.pose());
    }
  }
  bt::BehaviorTreeFactory factory;
  nodes::registerMissionNodes(factory, &ctx);
  // The tree is checked before the robot moves (a load error exits 2).
  bt::Tree tree = factory.createTreeFromFile(tree_file, "", nodes::missionBlackboard(inputs), &sim.clock());
  if (resume) {
    removeReportKeepingJournal(out);
  } else {
    prepareOutputDirectory(out, a.flag("--force"), "--out");
  }
  const std::string journal_dir = out + "/journal";
  std::unique_ptr<nodes::JournalWriter> journal;
  if (journal_on) {
    if (!resume)
      createJournalDirectory(
          out, [&](const std::string& dir) { writeJournalHeader(dir, raw_args, params_file, eo.max_sim_time); });
    journal = std::make_unique<nodes::JournalWriter>(journal_dir, journal_options);
  }
  bt::FileLogger2 btlog(tree, out + "/mission.btlog");
  // What the robot cannot fetch from its start, said before it moves.
  const hw::sim::Fetchability fetchable = hw::sim::fetchability(world, p.robot.base);

  std::printf("trolleybot run: %s, seed %llu, tree %s\n", spec.c_str(), static_cast<unsigned long long>(seed),
              tree_file.c_str());
  std::printf("world %.0f m x %.0f m, %zu trolleys, reachable floor %.0f m², dock (%.2f, %.2f)\n",
              (world.bounds_max - world.bounds_min).x(), (world.bounds_max - world.bounds_min).y(),
              world.trolleys.size(), sim.coverage().reachableArea(), world.dock.pose.x, world.dock.pose.y);
  std::printf("time limit %.0f s of simulated time%s\n", eo.max_sim_time,
              a.has("--max-sim-time") ? "" : " (2 s per m² of reachable floor, at least 1800 s; --max-sim-time)");
  if (!fetchable.dock)
    std::printf("warning: from its start the robot cannot reach the dock: no trolley can be delivered\n");
  for (size_t i = 0; i < fetchable.trolleys.size(); ++i)
    if (!fetchable.trolleys[i])
      std::printf(
          "warning: trolley %zu at (%.1f, %.1f) cannot be fetched from the start (no way to its handle, or "
          "back to the dock with it)\n",
          i, world.trolleys[i].pose.x, world.trolleys[i].pose.y);
  std::fflush(stdout);
  g_stop_signal = 0;
  std::signal(SIGINT, onStopSignal);
  std::signal(SIGTERM, onStopSignal);
  eo.stop_requested = [] { return g_stop_signal != 0; };
  // --trace FILE (or TROLLEYBOT_TRACE=1: standard output): the robot's state
  // every second, each safety-stop episode and target selection, the events.
  std::unique_ptr<std::FILE, int (*)(std::FILE*)> trace_file(nullptr, std::fclose);
  std::FILE* trace = nullptr;
  if (a.has("--trace")) {
    trace_file.reset(std::fopen(a.get("--trace").c_str(), "w"));
    if (!trace_file) throw InputError("--trace", "cannot write '" + a.get("--trace") + "'");
    trace = trace_file.get();
  } else if (std::getenv("TROLLEYBOT_TRACE")) {
    trace = stdout;
  }
  TerminalSink sink(trace);
  eo.sink = &sink;
  std::vector<std::pair<double, double>> coverage{{0.0, sim.coverage().fraction()}};
  double next_sample = 1.0;
  // Room revisits (the exploration benchmark's measure), from the ground-truth rooms at 1 Hz.
  eval::RoomVisitCounter room_visits(world, sim.coverage());
  if (snap) {
    ArchiveReader r(snap->file("run.bin"), snap->dir + "/run.bin", "run", kRunVersion);
    r.section("report");
    const uint64_t n = r.count("coverage samples", 16);
    coverage.clear();
    for (uint64_t i = 0; i < n; ++i) {
      const double t = r.finite("sample time"), c = r.finite("sample coverage");
      coverage.push_back({t, c});
    }
    next_sample = r.finite("next sample");
    room_visits.load(r);
    r.end();
    eo.mission_start = resumed.start_time;
    eo.carried = resumed.tally;
    ctx.now = resumed.saved_at;
    ctx.log("resumed from the journal's snapshot " + std::to_string(snap->sequence) + " (saved at " +
            fixed(resumed.saved_at, 1) + " s)");
    std::printf("resumed from %s at %.1f s of the mission: %d trolleys collected so far\n", snap->dir.c_str(),
                resumed.saved_at - resumed.start_time, sim.collectedCount());
  } else if (resume) {
    std::printf("the journal holds no snapshot yet: the mission starts from the beginning\n");
  }
  // The journal: a snapshot every journal_period of the robot's clock, taken
  // between layout updates (serialising changes nothing the mission decides with).
  double next_snapshot = sim.clock().now() + journal_period;
  std::vector<double> serialize_ms;  // wall clock, statistics only
  const double kill_at = killAtFromEnvironment();
  if (journal)
    eo.checkpoint = [&](const std::function<nodes::MissionTally()>& tally) {
      const double now = sim.clock().now();
      if (now >= next_snapshot && !ctx.mapper.layoutPending()) {
        const auto t_snap = std::chrono::steady_clock::now();
        next_snapshot = now + journal_period;
        nodes::SnapshotFiles files = nodes::missionSnapshot(ctx, tally());
        {
          ArchiveWriter w("simulator", 1);
          sim.saveState(w);
          files.push_back({"sim.bin", w.finish()});
        }
        {
          ArchiveWriter w("run", kRunVersion);
          w.section("report");
          w.u64(coverage.size());
          for (const auto& [t, c] : coverage) {
            w.f64(t);
            w.f64(c);
          }
          w.f64(next_sample);
          room_visits.save(w);
          files.push_back({"run.bin", w.finish()});
        }
        journal->submit(std::move(files), now);
        // The loop's share of a snapshot (the copy; the writing is the writer's thread's).
        serialize_ms.push_back(
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t_snap).count());
      }
      // The test hook of the kill-and-resume tests: SIGKILL at a moment of the
      // robot's clock, once the newest snapshot is on the disk (a reproducible kill).
      if (kill_at >= 0.0 && now >= kill_at) {
        journal->flush();
        std::fflush(stdout);
        ::kill(::getpid(), SIGKILL);
      }
    };
  nodes::Executive exec(ctx, tree, eo);
  char cov_text[64];
  const nodes::MissionResult r = exec.run(
      [&](const nodes::MissionContext& c) {
        if (c.now >= next_sample) {
          coverage.push_back({c.now, sim.coverage().fraction()});
          room_visits.observe(sim.pose().position());
          next_sample += 1.0;
          if (sink.tracing()) {
            // The pose the mission holds and the odometry's, against the truth.
            const nodes::Localizer::Stats& l = c.localizer.stats();
            const Pose2 est = c.localizer.correct(sim.pose()), truth = sim.baseState().pose, odom = sim.pose();
            char line[400];
            std::snprintf(line, sizeof line,
                          "localization t=%.2f error %.3f m %.2f deg odometry %.3f m %.2f deg matches %d accepted %d "
                          "applied %d tracked %d track_applied %d last_rejection %s",
                          c.now, (est.position() - truth.position()).norm(),
                          std::abs(wrapAngle(est.yaw - truth.yaw)) * 180.0 / M_PI,
                          (odom.position() - truth.position()).norm(),
                          std::abs(wrapAngle(odom.yaw - truth.yaw)) * 180.0 / M_PI, l.matches, l.accepted, l.applied,
                          l.tracked, l.track_applied, l.last_rejection.c_str());
            sink.trace(line);
            // Where the simulator's people stand (ground truth: what the map may keep of them).
            const std::vector<hw::sim::Person> people = sim.people();
            if (!people.empty()) {
              std::snprintf(line, sizeof line, "people t=%.2f", c.now);
              std::string text = line;
              for (const hw::sim::Person& person : people) {
                std::snprintf(line, sizeof line, " (%.2f, %.2f)%s", person.position.x(), person.position.y(),
                              person.waiting_since >= 0.0  ? " waiting"
                              : person.pause_until > c.now ? " standing"
                                                           : "");
                text += line;
              }
              sink.trace(text);
            }
          }
        }
      },
      [&] {
        std::snprintf(cov_text, sizeof cov_text, "coverage %5.1f %%", 100.0 * sim.coverage().fraction());
        return std::string(cov_text);
      });
  // The handlers stay until the report is written: a second Ctrl-C while it
  // is written does not cut it short (the mission has ended already).
  btlog.flush();
  coverage.push_back({sim.clock().now(), sim.coverage().fraction()});
  // The journal's last snapshot on the disk, then its end marked: a mission
  // that ended is not resumed.
  nodes::JournalWriter::Stats journal_stats;
  if (journal) {
    try {
      journal->flush();
    } catch (const InputError& e) {
      std::printf("warning: the journal could not be written: %s\n", e.what());
    }
    journal_stats = journal->stats();
    journal.reset();
    // A re-alignment that failed ended nothing: the robot did not move, and
    // put back where the journal has it, the mission may be resumed again.
    // Nor does a stop on request (Ctrl-C, SIGTERM: as the ROS node's
    // shutdown): the mission goes on from its last snapshot.
    if (ctx.localizer.stats().realign == "failed")
      std::printf("the journal stays open: with the robot back where it was, run --resume %s --odometry-restarted\n",
                  out.c_str());
    else if (r.outcome == "aborted")
      std::printf("the journal stays open: run --resume %s continues the mission\n", out.c_str());
    else
      writeFileAtomically(journal_dir + "/ENDED", r.outcome + "\n");
  }

  const std::vector<TrolleyFate> fates = fatesOf(world, sim, ctx, fetchable, p.robot.base, r);
  const int collected = sim.collectedCount();
  std::vector<double> planning = ctx.navigator.planningTimes();
  std::vector<double> selection = ctx.selection_ms;

  // summary.json
  // The floor the car-like body can drive to (CarReachability): on an
  // imported building it leaves out rooms behind doors this base cannot pass.
  const hw::sim::FloorGrid& floor = sim.coverage().grid();
  const std::vector<uint8_t> drivable = hw::sim::drivableFloor(floor, world, p.robot.base);
  const double coverage_drivable = sim.coverage().fractionOf(drivable);
  size_t drivable_cells = 0;
  for (size_t i = 0; i < drivable.size(); ++i) drivable_cells += drivable[i] && sim.coverage().reachable()[i] ? 1 : 0;
  const double drivable_area = static_cast<double>(drivable_cells) * floor.resolution() * floor.resolution();
  {
    std::ofstream js(out + "/summary.json");
    js << "{\n";
    js << "  \"outcome\": " << jsonString(r.outcome) << ",\n";
    js << "  \"reason\": " << jsonString(r.reason) << ",\n";
    js << "  \"max_sim_time_s\": " << eo.max_sim_time << ",\n";
    js << "  \"dock_reachable\": " << (fetchable.dock ? "true" : "false") << ",\n";
    js << "  \"world\": " << jsonString(spec) << ",\n  \"seed\": " << seed << ",\n";
    js << "  \"tree\": " << jsonString(tree_file) << ",\n";
    js << "  \"sim_time_s\": " << r.sim_time << ",\n  \"wall_time_s\": " << r.wall_time << ",\n";
    js << "  \"realtime_factor\": " << (r.wall_time > 0 ? r.sim_time / r.wall_time : 0.0) << ",\n";
    js << "  \"distance_m\": " << r.distance << ",\n";
    js << "  \"strategy\": " << jsonString(p.skills.targets.strategy) << ",\n";
    // Entries into a ground-truth room left before with unseen floor (docs/exploration.md).
    js << "  \"room_entries\": " << room_visits.entries() << ",\n";
    js << "  \"room_revisits\": " << room_visits.revisits() << ",\n";
    js << "  \"rooms_counted\": " << room_visits.rooms() << ",\n";
    js << "  \"coverage\": " << sim.coverage().fraction() << ",\n";
    js << "  \"coverage_drivable\": " << coverage_drivable << ",\n";
    js << "  \"reachable_floor_m2\": " << sim.coverage().reachableArea() << ",\n";
    js << "  \"drivable_floor_m2\": " << drivable_area << ",\n";
    js << "  \"resumed_from_s\": " << (snap ? resumed.saved_at - resumed.start_time : -1.0) << ",\n";
    std::vector<double> written_bytes(journal_stats.written_bytes.begin(), journal_stats.written_bytes.end());
    int64_t written_total = 0;
    for (int64_t b : journal_stats.written_bytes) written_total += b;
    js << "  \"journal\": {\"on\": " << (journal_on ? "true" : "false") << ", \"snapshots\": " << journal_stats.written
       << ", \"replaced\": " << journal_stats.replaced << ", \"bytes\": " << journal_stats.bytes
       << ", \"written_bytes_median\": " << eval::median(written_bytes)
       << ", \"written_bytes_total\": " << written_total << ", \"deltas\": " << journal_stats.deltas
       << ", \"write_ms_median\": " << eval::median(journal_stats.write_ms)
       << ", \"serialize_ms_median\": " << eval::median(serialize_ms)
       << ", \"serialize_ms_max\": " << maxOf(serialize_ms) << ", \"error\": " << jsonString(journal_stats.error)
       << "},\n";
    js << "  \"trolleys_total\": " << world.trolleys.size() << ",\n";
    js << "  \"trolleys_collected\": " << collected << ",\n";
    // Those the robot could still fetch at the end (not behind a closed door, not beyond its reach).
    js << "  \"trolleys_reachable\": "
       << std::count_if(fates.begin(), fates.end(), [](const TrolleyFate& f) { return f.fetchable; }) << ",\n";
    js << "  \"collisions\": " << sim.collisions().size() << ",\n";
    js << "  \"safety_stops\": " << r.safety_stops << ",\n";
    js << "  \"safety_stop_episodes\": " << r.safety_stop_episodes << ",\n";
    js << "  \"blind_stops\": " << r.blind_stops << ",\n";
    js << "  \"frames_repeated\": " << r.frames_repeated << ",\n";
    js << "  \"map_cells_forgotten\": " << ctx.mapper.forgottenCells() << ",\n";
    {
      const hw::sim::FaultCounts& f = sim.faultCounts();
      // The robot's pose as its odometry reports it, against the truth.
      const Pose2 said = sim.pose(), truth = sim.baseState().pose;
      js << "  \"faults\": {\"frames_dropped\": " << f.frames_dropped << ", \"bursts\": " << f.bursts
         << ", \"frames_frozen\": " << f.frames_frozen << ", \"false_positives\": " << f.false_positives
         << ", \"grasps_failed\": " << f.grasps_failed << ", \"slips\": " << f.slips
         << ", \"odometry_jumped\": " << (f.jumped ? "true" : "false") << ", \"people\": " << p.sim.faults.people
         << ", \"person_waits\": " << f.person_waits << ", \"door_closed_at\": " << f.door_closed_at
         << ", \"door\": " << f.door << ", \"door_note\": " << jsonString(f.door_note)
         << ", \"trolleys_cut_off\": " << f.trolleys_cut_off.size() << ", \"trolleys_moved\": " << f.moves.size()
         << ", \"people_at_end\": [";
      const std::vector<hw::sim::Person> people = sim.people();
      for (size_t i = 0; i < people.size(); ++i)
        js << (i ? ", " : "") << "[" << people[i].position.x() << ", " << people[i].position.y() << "]";
      js << "]"
         << ", \"odometry_error_m\": " << (said.position() - truth.position()).norm()
         << ", \"odometry_error_deg\": " << std::abs(wrapAngle(said.yaw - truth.yaw)) * 180.0 / M_PI
         << ", \"settings\": {";
      // The sim.faults options the mission ran with (a bench's record).
      bool first = true;
      hw::sim::faultOptionTable().forEachValue(p.sim.faults, [&](const std::string& key, const std::string& value) {
        js << (first ? "" : ", ") << jsonString(key) << ": " << jsonString(value);
        first = false;
      });
      js << "}},\n";
    }
    {
      // Scan-to-map matching against the drift: the mission's pose (the
      // odometry's, corrected) against the truth.
      const Pose2 est = ctx.localizer.correct(sim.pose()), truth = sim.baseState().pose;
      js << "  \"localization\": {" << localizationJsonFields(ctx.localizer, p.world_model.localization.enabled)
         << ", \"pose_error_m\": " << (est.position() - truth.position()).norm()
         << ", \"pose_error_deg\": " << std::abs(wrapAngle(est.yaw - truth.yaw)) * 180.0 / M_PI << "},\n";
    }
    // Frontiers given up as unreachable (their reasons are in the events): a
    // mission can end complete with parts of the building it could not reach.
    js << "  \"frontiers_abandoned\": " << ctx.memory.givenUpFrontiers().size() << ",\n";
    js << "  \"collision_events\": [";
    for (size_t i = 0; i < sim.collisions().size(); ++i) {
      const hw::sim::CollisionEvent& e = sim.collisions()[i];
      js << (i ? ", " : "") << "{\"t\": " << e.stamp << ", \"x\": " << e.pose.x << ", \"y\": " << e.pose.y
         << ", \"yaw\": " << e.pose.yaw << ", \"with\": " << jsonString(hw::sim::toString(e.with))
         << ", \"trolley\": " << e.trolley << "}";
    }
    js << "],\n";
    js << "  \"scans\": " << r.scans << ",\n  \"ticks\": " << r.ticks << ",\n";
    js << "  \"replans\": " << ctx.navigator.totalReplans() << ",\n";
    // Per node type: how often it ran and how it ended (retries, waits, back-ups).
    js << "  \"nodes\": {";
    {
      bool first = true;
      for (const auto& [id, n] : r.node_counts) {
        if (id.empty()) continue;
        js << (first ? "" : ", ") << jsonString(id) << ": {\"started\": " << n.started
           << ", \"succeeded\": " << n.succeeded << ", \"failed\": " << n.failed << ", \"halted\": " << n.halted << "}";
        first = false;
      }
    }
    js << "},\n";
    // Wall-clock statistics (never decided with): median, max, how many and
    // their total in seconds (where the time goes; a tick's total holds the
    // selection and planning it ran).
    auto timing = [&](const char* key, const std::vector<double>& v) {
      double total = 0.0;
      for (double x : v) total += x;
      js << "  \"" << key << "\": {\"median\": " << eval::median(v) << ", \"max\": " << maxOf(v)
         << ", \"count\": " << v.size() << ", \"total_s\": " << total / 1000.0 << "},\n";
    };
    timing("mapping_ms", r.times.mapping);
    timing("selection_ms", selection);
    timing("planning_ms", planning);
    timing("control_ms", r.times.control);
    timing("tick_ms", r.times.tick);
    timing("simulation_ms", r.times.robot_step);
    // A period's own work on the loop's thread (sense with mapping's share
    // there, decide, act; not the robot's step, not waits for workers): what
    // a robot's control period must fit.
    {
      const std::vector<double>& v = r.times.period;
      js << "  \"period_ms\": {\"median\": " << eval::percentile(v, 0.5) << ", \"p99\": " << eval::percentile(v, 0.99)
         << ", \"p99_9\": " << eval::percentile(v, 0.999) << ", \"max\": " << eval::percentile(v, 1.0)
         << ", \"count\": " << v.size() << "},\n";
    }
    js << "  \"wait_ms\": " << r.times.wait_ms << ",\n";
    js << "  \"worker_jobs\": " << r.jobs << ",\n";
    js << "  \"stale_results\": " << r.stale_results << ",\n";
    {
      // The planning work's units against its wall clock: W's calibration
      // (skills.workers.planning_per_period is units per 50 ms period).
      int64_t work = 0;
      for (int64_t w : ctx.navigator.planningWork()) work += w;
      double ms = 0.0;
      for (double x : planning) ms += x;
      js << "  \"planning_work\": {\"units\": " << work << ", \"units_per_ms\": " << (ms > 0 ? work / ms : 0.0)
         << "},\n";
      int64_t swork = 0;
      for (int64_t w : ctx.selection_work) swork += w;
      double sms = 0.0;
      for (size_t i = 0; i < ctx.selection_work.size() && i < selection.size(); ++i) sms += selection[i];
      js << "  \"selection_work\": {\"units\": " << swork << ", \"units_per_ms\": " << (sms > 0 ? swork / sms : 0.0)
         << "},\n";
    }
    js << "  \"trolleys\": [\n";
    for (size_t i = 0; i < fates.size(); ++i) {
      const TrolleyFate& f = fates[i];
      js << "    {\"world_index\": " << f.world_index << ", \"x\": " << f.pose.x << ", \"y\": " << f.pose.y
         << ", \"mission_id\": " << f.mission_id << ", \"fate\": " << jsonString(f.fate)
         << ", \"fetchable\": " << (f.fetchable ? "true" : "false") << ", \"first_seen_s\": " << f.first_seen
         << ", \"collected_at_s\": " << f.collected_at << ", \"reason\": " << jsonString(f.reason) << "}"
         << (i + 1 < fates.size() ? "," : "") << "\n";
    }
    js << "  ],\n  \"events\": [\n";
    for (size_t i = 0; i < ctx.events.size(); ++i)
      js << "    {\"t\": " << ctx.events[i].t << ", \"what\": " << jsonString(ctx.events[i].what) << "}"
         << (i + 1 < ctx.events.size() ? "," : "") << "\n";
    js << "  ]\n}\n";
  }
  {
    std::ofstream csv(out + "/coverage.csv");
    csv << "time,coverage\n";
    for (const auto& [t, c] : coverage) csv << t << ',' << c << '\n';
  }
  hw::sim::writeCoveragePlot({{"find and fetch", coverage}}, "coverage of the reachable floor", out + "/coverage.png");
  {
    std::vector<std::pair<Vec2, std::string>> notes;
    for (const TrolleyFate& f : fates) notes.push_back({f.pose.position(), f.fate});
    eval::writeHybridMapPng(ctx.mapper.map(), sim.world(),  // with the door that closed, if one did
                            "the final hybrid map: " + r.outcome + ", " + std::to_string(collected) + "/" +
                                std::to_string(world.trolleys.size()) + " trolleys collected",
                            out + "/map.png", &sim.trajectory(), &p.robot.base, nullptr, 0.0, &notes);
  }
  ctx.mapper.save(out + "/map");
  writeMissionState(out + "/mission_state.txt", ctx);
  std::printf("outcome: %s%s%s\n", r.outcome.c_str(), r.reason.empty() ? "" : " — ", r.reason.c_str());
  std::printf("trolleys collected: %d/%zu\n", collected, world.trolleys.size());
  std::printf("coverage: %.4f (of the floor the body can drive to: %.4f, %.0f of %.0f m²)\n", sim.coverage().fraction(),
              coverage_drivable, drivable_area, sim.coverage().reachableArea());
  std::printf("collisions: %zu\nsafety stops: %d (in %d episodes)\n", sim.collisions().size(), r.safety_stops,
              r.safety_stop_episodes);
  std::printf("map: %ld cells forgotten (occupied where they had been free, then unhit %.0f s)\n",
              ctx.mapper.forgottenCells(), p.world_model.occupancy.forget_moved_after);
  {
    const hw::sim::FaultCounts& f = sim.faultCounts();
    if (p.sim.faults.people > 0)
      std::printf("people walking: %d (they waited for the robot %.0f s in all)\n", p.sim.faults.people,
                  static_cast<double>(f.person_waits) / p.sim.control_rate);
    if (f.door_closed_at >= 0.0)
      std::printf("door %d closed at %.0f s, %zu trolley(s) behind it\n", f.door, f.door_closed_at,
                  f.trolleys_cut_off.size());
    else if (!f.door_note.empty())
      std::printf("%s\n", f.door_note.c_str());
    for (const hw::sim::FaultCounts::Move& m : f.moves)
      std::printf("trolley %d moved at %.0f s from (%.1f, %.1f) to (%.1f, %.1f)\n", m.trolley, m.t, m.from.x, m.from.y,
                  m.to.x, m.to.y);
  }
  if (p.sim.faults.odometry_drift > 0.0 || p.sim.faults.yaw_drift != 0.0 || p.sim.faults.jump_time >= 0.0) {
    const Pose2 est = ctx.localizer.correct(sim.pose()), said = sim.pose(), truth = sim.baseState().pose;
    std::printf(
        "odometry off by %.2f m at the end; the mission's pose (scan matching: %d of %d matches applied) by %.2f m\n",
        (said.position() - truth.position()).norm(), ctx.localizer.stats().applied, ctx.localizer.stats().matches,
        (est.position() - truth.position()).norm());
  }
  if (!ctx.memory.givenUpFrontiers().empty())
    std::printf("frontiers abandoned: %zu (no path for the robot; see the events)\n",
                ctx.memory.givenUpFrontiers().size());
  std::printf("sim time: %.1f s, wall time: %.1f s (%.1fx real time), distance %.1f m\n", r.sim_time, r.wall_time,
              r.wall_time > 0 ? r.sim_time / r.wall_time : 0.0, r.distance);
  // The world's trolleys by index; the events name the mission's ids.
  for (const TrolleyFate& f : fates)
    std::printf("  trolley %d at (%.1f, %.1f)%s: %s%s%s\n", f.world_index, f.pose.x, f.pose.y,
                f.mission_id >= 0 ? (" (the events' trolley " + std::to_string(f.mission_id) + ")").c_str() : "",
                f.fate.c_str(), f.reason.empty() ? "" : " — ", f.reason.c_str());
  std::printf("wrote %s/summary.json, coverage.csv, coverage.png, map.png, mission.btlog, map/, mission_state.txt\n",
              out.c_str());
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  if (r.outcome == "aborted") return 130;
  return r.outcome == "complete" ? 0 : 1;
}

}  // namespace

/// The report files `run` writes into its directory (a used directory is
/// refused unless --force, which removes these first).
double killAtFromEnvironment() {
  const char* env = std::getenv("TROLLEYBOT_KILL_AT");
  if (!env) return -1.0;
  char* end = nullptr;
  const double t = std::strtod(env, &end);
  if (end == env || *end != '\0' || !std::isfinite(t) || t < 0.0)
    throw InputError("TROLLEYBOT_KILL_AT",
                     "expects the mission's time in seconds (>= 0), got '" + std::string(env) + "'");
  return t;
}

void removeReportKeepingJournal(const std::string& out) {
  for (const char* f : kReportFiles)
    if (std::string(f) != "journal") std::filesystem::remove_all(std::filesystem::path(out) / f);
}

void createJournalDirectory(const std::string& out, const std::function<void(const std::string& dir)>& write_header) {
  const std::string journal_dir = out + "/journal";
  std::filesystem::remove_all(journal_dir + ".new");
  std::filesystem::create_directories(journal_dir + ".new");
  write_header(journal_dir + ".new");
  std::filesystem::rename(journal_dir + ".new", journal_dir);
  syncDirectory(out);
}

const char* const kReportFiles[8] = {"summary.json",  "coverage.csv",      "coverage.png", "map.png",
                                     "mission.btlog", "mission_state.txt", "map",          "journal"};

namespace {
/// --force for --out; a ROS node's ~force (/node/force) for its /node/out.
std::string forceName(const std::string& flag) {
  return flag == "--out" ? "--force" : flag.substr(0, flag.rfind('/') + 1) + "force";
}
}  // namespace

void prepareOutputDirectory(const std::string& out, bool force, const std::string& flag) {
  namespace fs = std::filesystem;
  if (fs::exists(out) && !fs::is_directory(out)) throw InputError(flag, "'" + out + "' is a file, not a directory");
  std::vector<std::string> found;
  for (const char* f : kReportFiles)
    if (fs::exists(fs::path(out) / f)) found.push_back(f);
  if (!found.empty() && !force)
    throw InputError(flag, "'" + out + "' holds an earlier mission's report (" + found.front() +
                               (found.size() > 1 ? ", ..." : "") + "): choose another directory or pass " +
                               forceName(flag) + " to replace it");
  for (const std::string& f : found) fs::remove_all(fs::path(out) / f);
  fs::create_directories(out);
}

std::string localizationJsonFields(const nodes::Localizer& localizer, bool enabled) {
  const nodes::Localizer::Stats& l = localizer.stats();
  std::ostringstream js;
  js << "\"enabled\": " << (enabled ? "true" : "false") << ", \"matches\": " << l.matches
     << ", \"accepted\": " << l.accepted << ", \"applied\": " << l.applied << ", \"tracked\": " << l.tracked
     << ", \"track_applied\": " << l.track_applied << ", \"track_lost\": " << l.track_lost << ", \"jumps\": " << l.jumps
     << ", \"over_budget\": " << l.over_budget << ", \"new_ground\": " << l.new_ground
     << ", \"dock_sightings\": " << l.dock_sightings << ", \"dock_refused\": " << l.dock_refused
     << ", \"dock_jumps\": " << l.dock_jumps << ", \"dock_largest_offset_m\": " << l.dock_largest_offset
     << ", \"track_ms_median\": " << eval::median(l.track_ms) << ", \"track_ms_max\": " << maxOf(l.track_ms)
     << ", \"largest_offset_m\": " << l.largest_offset << ", \"match_ms_median\": " << eval::median(l.match_ms)
     << ", \"match_ms_max\": " << maxOf(l.match_ms) << ", \"last_rejection\": " << jsonString(l.last_rejection)
     << ", \"realign\": " << jsonString(l.realign) << ", \"realign_scans\": " << l.realign_scans
     << ", \"realign_offset_m\": " << l.realign_offset << ", \"realign_offset_deg\": " << l.realign_offset_deg;
  return js.str();
}

void writeMissionState(const std::string& file, const nodes::MissionContext& ctx) {
  std::ofstream st(file);
  st << "trolleybot-mission-state 1\n";
  for (const skills::KnownTrolley& k : ctx.trolleys.trolleys())
    st << "trolley " << k.id << ' ' << skills::toString(k.state) << ' ' << k.pose.x << ' ' << k.pose.y << ' '
       << k.pose.yaw << ' ' << k.first_seen << ' ' << k.collected_at << ' ' << k.proposal << " \"" << k.reason
       << "\"\n";
  for (const Vec2& b : ctx.memory.givenUpFrontiers()) st << "blacklist " << b.x() << ' ' << b.y() << '\n';
}

int runMission(const std::vector<std::string>& args) {
  std::vector<OptionDoc> options{
      {"--world", "WORLD", "the world (default gen:office?seed=1&trolleys=4)"},
      {"--tree", "FILE.xml", "the mission tree (default trees/find_and_fetch.xml)"},
      {"--config", "FILE", "parameter file (same as --params)"},
      {"--seed", "K", "simulator seed (default 1)"},
      {"--out", "DIR", "output directory (default out/mission)"},
      {"--max-sim-time", "S",
       "the mission ends (timeout) after S simulated seconds (default: 2 s per m² of reachable floor, at least 1800)"},
      {"--force", "", "replace the report of an earlier mission in --out (refused otherwise)"},
      {"--trace", "FILE",
       "write the robot's state (and where the simulator's people stand) every second, each safety-stop "
       "episode and target selection, and the events to FILE (TROLLEYBOT_TRACE=1: to standard output)"},
      {"--area", "X0,Y0,X1,Y1", "the area to explore, a box in the world frame [m] (default the world's bounds)"},
      {"--tick-rate", "HZ", "BT ticks per simulated second (default 10)"},
      {"--progress", "S", "a progress line every S simulated seconds (default 10)"},
      {"--quiet", "", "no progress lines"},
      {"--resume", "DIR",
       "continue the mission in DIR from its journal (DIR/journal: its world, seed, tree and parameters; no other "
       "option is needed)"},
      {"--fresh", "", "with --resume: start the journal's mission anew (the old journal is kept as journal.old-N)"},
      {"--odometry-restarted", "",
       "with --resume: the odometry restarted at the origin where the robot stands (as a robot's does with its "
       "process); the first scans re-align it with the saved map before the robot moves, or the mission gives up"},
      {"--no-journal", "", "do not journal the mission (it cannot be resumed)"},
      {"--journal-period", "S", "a journal snapshot every S simulated seconds (default 10)"},
      {"--journal-whole", "",
       "write every journal snapshot whole (by default a large file is written as its changes since the last "
       "snapshot)"}};
  for (auto& o : parameterOptions()) options.push_back(o);
  static const CommandSpec spec{
      "run",
      "",
      "the find-and-fetch mission in the built-in simulator, with its report",
      std::string("Runs the mission tree on the simulated robot in one deterministic loop (LiDAR 10 Hz,\n"
                  "control 20 Hz, the tree at --tick-rate, all on simulated time): explore, inspect\n"
                  "proposals, collect every trolley to the dock, until exploration is complete. The mission\n"
                  "sees the world only through the robot's sensors; ground truth scores the summary. Prints\n"
                  "progress lines and the outcome; writes DIR/summary.json (outcome complete|incomplete|\n"
                  "gave_up|timeout|error|aborted with its reason — always, also after a node error or Ctrl-C —\n"
                  "times, distance, coverage, trolleys and what became of each, collisions, safety stops,\n"
                  "stage times), coverage.csv and coverage.png, map.png (the final hybrid map with the\n"
                  "trajectory), mission.btlog (Groot2), the saved hybrid map in map/ and mission_state.txt.\n"
                  "Exit 0 when complete, 1 otherwise, 130 when aborted, 2 for bad input (a tree that does\n"
                  "not load, an --area that misses the world, a --out holding an earlier report without\n"
                  "--force: all rejected before the robot moves).\n\n") +
          kWorldForms,
      0,
      0,
      options};
  if (printHelpIfAsked(spec, args)) return 0;
  const CliArgs given(spec, args);
  if (!given.has("--resume")) {
    if (given.flag("--fresh")) throw InputError("--fresh", "goes with --resume DIR");
    if (given.flag("--odometry-restarted")) throw InputError("--odometry-restarted", "goes with --resume DIR");
    return run(given, args, nullptr);
  }
  // run --resume DIR [--fresh]: the mission's arguments are the journal's.
  namespace fs = std::filesystem;
  for (const std::string& k : args)
    if (k.compare(0, 2, "--") == 0 && k != "--resume" && k != "--fresh" && k != "--quiet" &&
        k != "--odometry-restarted")
      throw InputError(k,
                       "run --resume takes its options from the journal (only --fresh, --quiet and "
                       "--odometry-restarted go with it)");
  if (given.flag("--fresh") && given.flag("--odometry-restarted"))
    throw InputError("--odometry-restarted", "a mission started anew (--fresh) has no saved map to re-align with");
  Resume resume;
  resume.dir = given.get("--resume");
  resume.odometry_restarted = given.flag("--odometry-restarted");
  const std::string journal = resume.dir + "/journal";
  if (!fs::is_directory(journal))
    throw InputError("--resume", "'" + resume.dir + "' holds no mission journal (no " + journal + "/)");
  // --fresh takes the inputs as they are now; a resume, only as they were.
  std::vector<std::string> margs = readJournalHeader(journal, !given.flag("--fresh"));
  if (fs::exists(journal + "/ENDED")) {
    const std::string outcome = readFile(journal + "/ENDED");
    throw InputError("--resume", "the mission in '" + resume.dir + "' has ended (" +
                                     outcome.substr(0, outcome.find('\n')) + "); its report is " + resume.dir +
                                     "/summary.json");
  }
  if (given.flag("--fresh")) {
    // A new mission with the journal's arguments; the old journal is kept.
    int k = 1;
    while (fs::exists(journal + ".old-" + std::to_string(k))) ++k;
    const std::string kept = journal + ".old-" + std::to_string(k);
    std::vector<std::string> fresh = margs;
    fs::rename(journal, kept);
    // The parameter file the header names was inside the journal that moved.
    for (std::string& v : fresh)
      if (v == (fs::absolute(journal) / "params.yaml").string()) v = (fs::absolute(kept) / "params.yaml").string();
    std::printf("starting the mission in %s anew; the old journal is %s\n", resume.dir.c_str(), kept.c_str());
    for (const char* f : kReportFiles) {
      const fs::path old = fs::path(resume.dir) / f;
      if (std::string(f) != "journal" && fs::exists(old)) fs::rename(old, fs::path(kept) / f);
    }
    fresh.push_back("--out");
    fresh.push_back(resume.dir);
    if (given.flag("--quiet")) fresh.push_back("--quiet");
    return run(CliArgs(spec, fresh), fresh, nullptr);
  }
  resume.snapshot = nodes::readNewestSnapshot(journal);
  margs.push_back("--out");
  margs.push_back(resume.dir);
  if (given.flag("--quiet")) margs.push_back("--quiet");
  std::optional<CliArgs> parsed;
  try {
    parsed.emplace(spec, margs);
  } catch (const InputError& e) {  // the header's arguments, not the command line's
    throw InputError(journal + "/header.txt", e.what());
  }
  return run(*parsed, margs, &resume);
}

}  // namespace trolleybot::apps
