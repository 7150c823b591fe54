// `trolleybot bench explore`: the exploration benchmark (docs/exploration.md).
// Every (world, strategy, seed) is one explore-only mission of `trolleybot
// run` in its own process (so that --jobs runs them side by side and a
// crash costs one run), written into its own directory with its usual
// report; the bench then reads the reports back and writes the curves and
// the tables. A run whose directory holds `bench_done` is not run again:
// a bench that was stopped goes on where it stopped.

#include "apps/bench_commands.h"

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include "apps/cli_args.h"
#include "apps/run_command.h"
#include "common/errors.h"
#include "eval/exploration_eval.h"
#include "eval/segmentation_eval.h"
#include "skills/target_options.h"

#ifndef TROLLEYBOT_DATA_DIR
#define TROLLEYBOT_DATA_DIR "../shared/data"
#endif

namespace trolleybot::apps {

namespace fs = std::filesystem;

namespace {

/// The shared test data (the ipa floor plans): TROLLEYBOT_DATA, else the build's.
std::string dataDir() {
  if (const char* env = std::getenv("TROLLEYBOT_DATA")) return env;
  return TROLLEYBOT_DATA_DIR;
}

/// "1-10", "1,3,5", "1-3,7".
std::vector<int> parseSeeds(const std::string& text) {
  std::vector<int> seeds;
  std::stringstream ss(text);
  std::string item;
  auto number = [&](const std::string& s) {
    size_t used = 0;
    int v = -1;
    try {
      v = std::stoi(s, &used);
    } catch (...) {
      used = 0;
    }
    if (used != s.size() || v < 0 || s.empty())
      throw InputError("--seeds", "expected seeds like 1-10 or 1,3,5, got '" + text + "'");
    return v;
  };
  while (std::getline(ss, item, ',')) {
    const size_t dash = item.find('-');
    if (dash == std::string::npos) {
      seeds.push_back(number(item));
      continue;
    }
    const int a = number(item.substr(0, dash)), b = number(item.substr(dash + 1));
    if (b < a || b - a > 10000) throw InputError("--seeds", "'" + item + "' is not a range a-b with a <= b");
    for (int s = a; s <= b; ++s) seeds.push_back(s);
  }
  if (seeds.empty()) throw InputError("--seeds", "no seed in '" + text + "'");
  std::sort(seeds.begin(), seeds.end());
  seeds.erase(std::unique(seeds.begin(), seeds.end()), seeds.end());
  return seeds;
}

std::vector<std::string> splitList(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) out.push_back(item);
  return out;
}

struct BenchWorld {
  std::string name;      ///< as given: office, terminal, ipa:NAME, or a file
  std::string file_key;  ///< for file names: office, terminal, ipa_NAME, the file's stem
  std::vector<int> seeds;
  std::string spec(int seed) const {
    if (name == "office" || name == "terminal") return "gen:" + name + "?seed=" + std::to_string(seed) + "&trolleys=0";
    if (name.rfind("ipa:", 0) == 0)
      return dataDir() + "/floorplans/ipa/" + name.substr(4) +
             "_furnitures.png?resolution=0.05&seed=" + std::to_string(seed) + "&trolleys=0";
    return name;
  }
};

BenchWorld benchWorld(const std::string& name, const std::vector<int>* seeds) {
  BenchWorld w;
  w.name = name;
  if (name == "office" || name == "terminal") {
    w.file_key = name;
  } else if (name.rfind("ipa:", 0) == 0) {
    const std::string plan = dataDir() + "/floorplans/ipa/" + name.substr(4) + "_furnitures.png";
    if (name.size() <= 4 || !fs::exists(plan))
      throw InputError("--worlds", "'" + name + "': no floor plan " + plan + " (TROLLEYBOT_DATA sets the data folder)");
    w.file_key = "ipa_" + name.substr(4);
  } else {
    if (!fs::exists(name))
      throw InputError("--worlds", "'" + name + "' is not office, terminal, ipa:NAME or an existing world file");
    w.file_key = fs::path(name).stem().string();
  }
  // The default seeds (docs/exploration.md): ten for the office, five elsewhere.
  if (seeds)
    w.seeds = *seeds;
  else
    for (int s = 1; s <= (name == "office" ? 10 : 5); ++s) w.seeds.push_back(s);
  return w;
}

/// The overrides every run of a profile gets (the same for every strategy and world).
std::vector<std::string> profileSets(const std::string& profile) {
  // Sec. V-B: exploration only, the paper's frontiers (known against
  // unknown: no near-only search for proposals).
  std::vector<std::string> sets{"world_model.frontiers.near_only=false"};
  if (profile == "fast") {
    // Half the LiDAR's beams and columns: the mapping's cost goes down
    // fourfold, the 10 m range and the map's resolution stay.
    sets.push_back("sim.lidar.rows=32");
    sets.push_back("sim.lidar.cols=512");
  } else if (profile != "default") {
    throw InputError("--profile", "expected default or fast, got '" + profile + "'");
  }
  return sets;
}

struct BenchRun {
  size_t world = 0;
  std::string strategy;
  int seed = 0;
  std::string dir;
};

/// A number after "key": in a summary.json of ours (flat keys; `within`
/// first narrows to an object such as "selection_ms"). NaN when absent.
double jsonNumber(const std::string& text, const std::string& key, const std::string& within = "") {
  size_t from = 0;
  if (!within.empty()) {
    from = text.find("\"" + within + "\":");
    if (from == std::string::npos) return std::nan("");
  }
  const size_t at = text.find("\"" + key + "\":", from);
  if (at == std::string::npos) return std::nan("");
  const char* begin = text.c_str() + at + key.size() + 3;
  char* end = nullptr;
  const double v = std::strtod(begin, &end);
  return end == begin ? std::nan("") : v;
}
std::string jsonText(const std::string& text, const std::string& key) {
  const size_t at = text.find("\"" + key + "\": \"");
  if (at == std::string::npos) return "";
  const size_t b = at + key.size() + 5;
  const size_t e = text.find('"', b);
  return e == std::string::npos ? "" : text.substr(b, e - b);
}

struct RunResult {
  bool present = false;
  std::string outcome;
  double sim_time = 0.0, max_sim_time = 0.0, distance = 0.0, coverage = 0.0;
  double selection_median_ms = 0.0, selection_max_ms = 0.0;
  int revisits = 0, entries = 0;
  std::vector<std::pair<double, double>> curve;
};

std::string readText(const std::string& path) {
  std::ifstream f(path);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

RunResult readRun(const BenchRun& run) {
  RunResult r;
  if (!fs::exists(run.dir + "/bench_done")) return r;
  const std::string js = readText(run.dir + "/summary.json");
  std::ifstream csv(run.dir + "/coverage.csv");
  if (js.empty() || !csv) throw InputError(run.dir, "marked done but its summary.json or coverage.csv is missing");
  r.present = true;
  r.outcome = jsonText(js, "outcome");
  r.sim_time = jsonNumber(js, "sim_time_s");
  r.max_sim_time = jsonNumber(js, "max_sim_time_s");
  r.distance = jsonNumber(js, "distance_m");
  r.coverage = jsonNumber(js, "coverage");
  r.selection_median_ms = jsonNumber(js, "median", "selection_ms");
  r.selection_max_ms = jsonNumber(js, "max", "selection_ms");
  const double revisits = jsonNumber(js, "room_revisits"), entries = jsonNumber(js, "room_entries");
  r.revisits = std::isfinite(revisits) ? static_cast<int>(revisits) : 0;
  r.entries = std::isfinite(entries) ? static_cast<int>(entries) : 0;
  std::string line;
  int line_no = 0;
  while (std::getline(csv, line)) {
    if (++line_no == 1) continue;
    const size_t comma = line.find(',');
    if (comma == std::string::npos) continue;
    r.curve.push_back({std::atof(line.substr(0, comma).c_str()), std::atof(line.substr(comma + 1).c_str())});
  }
  if (r.curve.empty() || std::isnan(r.sim_time) || r.outcome.empty())
    throw InputError(run.dir, "its summary.json or coverage.csv does not parse (remove the directory to run it again)");
  return r;
}

/// Runs `trolleybot run` for each of `runs` not done yet, `jobs` at a time.
/// Exit code 2 of a run (bad input) stops the bench.
void executeRuns(const std::vector<BenchRun>& runs, const std::vector<BenchWorld>& worlds,
                 const std::vector<std::string>& common, const std::map<std::string, std::string>& trees, int jobs,
                 const std::string& max_sim_time, bool quiet) {
  std::vector<size_t> todo;
  for (size_t i = 0; i < runs.size(); ++i)
    if (!fs::exists(runs[i].dir + "/bench_done")) todo.push_back(i);
  const size_t skipped = runs.size() - todo.size();
  std::printf("bench explore: %zu runs, %zu done before, %zu to run, %d at a time\n", runs.size(), skipped, todo.size(),
              jobs);
  std::fflush(stdout);
  const std::string self = fs::read_symlink("/proc/self/exe").string();
  std::map<pid_t, size_t> running;
  size_t next = 0, finished = 0;
  const auto t0 = std::chrono::steady_clock::now();
  std::string stop;  // why the bench stops early
  auto launch = [&](size_t i) {
    const BenchRun& run = runs[i];
    fs::create_directories(run.dir);
    std::vector<std::string> argv{self,      "run",
                                  "--world", worlds[run.world].spec(run.seed),
                                  "--seed",  std::to_string(run.seed),
                                  "--tree",  trees.at(run.strategy),
                                  "--out",   run.dir,
                                  "--force", "--quiet",
                                  "--set",   "skills.targets.strategy=" + run.strategy};
    for (const std::string& s : common) {
      argv.push_back("--set");
      argv.push_back(s);
    }
    if (!max_sim_time.empty()) {
      argv.push_back("--max-sim-time");
      argv.push_back(max_sim_time);
    }
    std::fflush(stdout);
    const pid_t pid = fork();
    if (pid < 0) {
      stop = "cannot start a run (fork failed)";
      return;
    }
    if (pid == 0) {
      const int fd = open((run.dir + "/run.log").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        dup2(fd, 1);
        dup2(fd, 2);
        close(fd);
      }
      std::vector<char*> cargv;
      for (std::string& s : argv) cargv.push_back(s.data());
      cargv.push_back(nullptr);
      execv(self.c_str(), cargv.data());
      _exit(127);
    }
    running[pid] = i;
  };
  while ((next < todo.size() && stop.empty()) || !running.empty()) {
    while (stop.empty() && next < todo.size() && static_cast<int>(running.size()) < jobs) launch(todo[next++]);
    int status = 0;
    const pid_t pid = waitpid(-1, &status, 0);
    if (pid < 0) break;
    auto it = running.find(pid);
    if (it == running.end()) continue;
    const BenchRun& run = runs[it->second];
    running.erase(it);
    ++finished;
    const int code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    const std::string what = worlds[run.world].name + " seed " + std::to_string(run.seed) + " " + run.strategy;
    // A mission that ended (complete or not) has its report; exit 1 without
    // one is a failure of the run itself (an error, out of memory).
    const bool reported = fs::exists(run.dir + "/summary.json") && fs::exists(run.dir + "/coverage.csv") &&
                          !jsonText(readText(run.dir + "/summary.json"), "outcome").empty();
    if ((code == 0 || code == 1) && reported) {
      std::ofstream(run.dir + "/bench_done") << "exit " << code << "\n";
      if (!quiet) {
        RunResult r;
        try {
          r = readRun(run);
        } catch (const InputError& e) {
          // A report that does not parse: not done, a rerun tries it again.
          fs::remove(run.dir + "/bench_done");
          std::printf("[%zu/%zu] %s: %s; not marked done\n", skipped + finished, runs.size(), what.c_str(), e.what());
          continue;
        }
        const double t95 = eval::timeToReach(r.curve, 0.95);
        const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double left = elapsed / finished * static_cast<double>(todo.size() - finished);
        char t95_text[32] = "not reached";
        if (t95 >= 0) std::snprintf(t95_text, sizeof t95_text, "%.0f s", t95);
        std::printf("[%zu/%zu] %s: %s at %.0f s, 95 %% %s, %.0f m; elapsed %.0f min, about %.0f min left\n",
                    skipped + finished, runs.size(), what.c_str(), r.outcome.c_str(), r.sim_time, t95_text, r.distance,
                    elapsed / 60.0, left / 60.0);
      }
    } else if (code == 2) {
      stop = what + ": bad input (see " + run.dir + "/run.log)";
    } else if (code == 130) {
      stop = "interrupted";
    } else {
      std::printf("[%zu/%zu] %s: exit %d without a report (see %s/run.log); not marked done, a rerun tries it again\n",
                  skipped + finished, runs.size(), what.c_str(), code, run.dir.c_str());
    }
    std::fflush(stdout);
  }
  if (!stop.empty()) throw InputError("bench explore", stop + "; the runs done so far are kept, run again to go on");
}

const double kLevels[] = {0.5, 0.8, 0.9, 0.95, 0.99};

/// A run's time to a coverage level; one that never reaches it counts at its time limit.
double levelTime(const RunResult& r, double level, bool* reached) {
  const double t = eval::timeToReach(r.curve, level);
  *reached = t >= 0.0;
  return t >= 0.0 ? t : r.max_sim_time;
}

std::string fmt(const char* f, double a) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, a);
  return buf;
}
std::string meanSdText(const std::vector<double>& v, const char* f = "%.0f") {
  const eval::MeanSd m = eval::meanSd(v);
  if (m.n == 0) return "–";
  return fmt(f, m.mean) + " ± " + fmt(f, m.sd);
}

int benchExplore(const CliArgs& a) {
  std::vector<int> seed_override;
  if (a.has("--seeds")) seed_override = parseSeeds(a.get("--seeds"));
  std::vector<BenchWorld> worlds;
  {
    const std::string list =
        a.get("--worlds", "office,terminal,ipa:Freiburg52_scan,ipa:lab_b_scan,ipa:Freiburg79_scan,ipa:lab_c_scan");
    for (const std::string& w : splitList(list))
      worlds.push_back(benchWorld(w, a.has("--seeds") ? &seed_override : nullptr));
    if (worlds.empty()) throw InputError("--worlds", "no world in '" + list + "'");
  }
  std::vector<std::string> strategies;
  {
    const std::string list = a.get("--strategies", "all");
    const std::vector<std::string>& known = skills::selectionStrategies();
    strategies = list == "all" ? known : splitList(list);
    for (const std::string& s : strategies)
      if (std::find(known.begin(), known.end(), s) == known.end())
        throw InputError("--strategies", "'" + s + "' is not tsppc, frontier, explore_lite, greedy_seg, fael or all");
    if (strategies.empty()) throw InputError("--strategies", "no strategy in '" + list + "'");
  }
  const std::string profile = a.get("--profile", "default");
  std::vector<std::string> common = profileSets(profile);
  for (const std::string& s : a.all("--set")) common.push_back(s);
  const std::string out = a.get("--out", "out/bench_explore");
  const int jobs = a.getInt("--jobs", 1, 1, 64);
  const std::string max_sim_time = a.has("--max-sim-time") ? a.get("--max-sim-time") : "";
  if (!max_sim_time.empty()) a.getDouble("--max-sim-time", 0.0, 1.0, 1e7);
  // Each strategy's tree: its re-selection rule (docs/exploration.md).
  std::map<std::string, std::string> trees;
  for (const std::string& s : skills::selectionStrategies())
    trees[s] = a.has("--tree") ? a.get("--tree")
                               : treesDir() + (s == "explore_lite" ? "/explore_lite.xml" : "/explore_only.xml");
  // The settings a half-finished bench ran with must be the ones it goes on with.
  fs::create_directories(out);
  {
    std::ostringstream settings;
    settings << "profile: " << profile << "\n";
    for (const std::string& s : common) settings << "set: " << s << "\n";
    if (!max_sim_time.empty()) settings << "max_sim_time: " << max_sim_time << "\n";
    if (a.has("--tree")) settings << "tree: " << a.get("--tree") << "\n";
    const std::string file = out + "/bench_settings.txt";
    if (fs::exists(file) && readText(file) != settings.str())
      throw InputError(
          out, "holds a bench run with other settings (" + file + "); use another --out, or remove it to start afresh");
    std::ofstream(file) << settings.str();
  }
  std::vector<BenchRun> runs;
  for (size_t w = 0; w < worlds.size(); ++w)
    for (int seed : worlds[w].seeds)
      for (const std::string& s : strategies)
        runs.push_back({w, s, seed, out + "/runs/" + worlds[w].file_key + "/" + s + "/seed_" + std::to_string(seed)});
  if (!a.flag("--no-run")) executeRuns(runs, worlds, common, trees, jobs, max_sim_time, a.flag("--quiet"));

  // The curves and the tables.
  std::map<std::tuple<size_t, std::string, int>, RunResult> results;
  for (const BenchRun& run : runs) results[{run.world, run.strategy, run.seed}] = readRun(run);
  std::ostringstream md;
  md << "# Exploration benchmark\n\n"
     << "`trolleybot bench explore` (docs/exploration.md), profile `" << profile
     << "`. Explore-only missions; coverage is the seen fraction of the reachable floor (ground truth). "
     << "Times are simulated seconds, mean ± sd over the seeds; a level a run never reached counts at its time "
        "limit and is marked (n not reached). Decision time is the wall clock of one target selection on this "
        "machine (median, max over the runs' medians and maxima).\n\n";
  std::ostringstream verdicts;
  for (size_t w = 0; w < worlds.size(); ++w) {
    const BenchWorld& world = worlds[w];
    std::ofstream csv(out + "/coverage_" + world.file_key + ".csv");
    csv << "time,coverage,strategy,seed\n";
    std::vector<eval::CoverageBand> bands;
    int horizon = 0;
    for (const auto& [key, r] : results)
      if (std::get<0>(key) == w && r.present)
        horizon = std::max(horizon, static_cast<int>(std::ceil(r.curve.back().first)));
    md << "## " << world.name << " (seeds " << world.seeds.front() << "–" << world.seeds.back()
       << "; the runs column says how many are done)\n\n";
    md << "| strategy | runs | 50 % [s] | 80 % [s] | 90 % [s] | 95 % [s] | 99 % [s] | path [m] | mean speed [m/s] | "
          "completed | room revisits | decision [ms] median / max |\n";
    md << "|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    std::map<std::string, std::map<int, double>> t95;  // strategy -> seed -> time to 95 %
    std::map<std::string, double> mean_revisits;
    for (const std::string& s : strategies) {
      std::vector<std::vector<double>> per_second;
      std::vector<double> level_times[5], path, speed, revisits, dec_median, dec_max;
      int missed[5] = {0, 0, 0, 0, 0}, completed = 0, present = 0;
      for (int seed : world.seeds) {
        const RunResult& r = results[{w, s, seed}];
        if (!r.present) continue;
        ++present;
        const std::vector<double> ps = eval::perSecond(r.curve, horizon);
        const int end = static_cast<int>(std::ceil(r.curve.back().first));
        for (int t = 0; t <= end && t < static_cast<int>(ps.size()); ++t)
          csv << t << ',' << ps[static_cast<size_t>(t)] << ',' << s << ',' << seed << '\n';
        per_second.push_back(ps);
        for (int k = 0; k < 5; ++k) {
          bool reached = false;
          level_times[k].push_back(levelTime(r, kLevels[k], &reached));
          missed[k] += reached ? 0 : 1;
        }
        t95[s][seed] = level_times[3].back();
        path.push_back(r.distance);
        speed.push_back(r.sim_time > 0 ? r.distance / r.sim_time : 0.0);
        revisits.push_back(r.revisits);
        dec_median.push_back(r.selection_median_ms);
        dec_max.push_back(r.selection_max_ms);
        completed += r.outcome == "complete" ? 1 : 0;
      }
      if (present == 0) continue;
      eval::CoverageBand band;
      band.name = s;
      for (int t = 0; t <= horizon; ++t) {
        std::vector<double> at;
        for (const std::vector<double>& ps : per_second) at.push_back(ps[static_cast<size_t>(t)]);
        const eval::MeanSd m = eval::meanSd(at);
        band.mean.push_back(m.mean);
        band.sd.push_back(m.sd);
      }
      bands.push_back(band);
      mean_revisits[s] = eval::meanSd(revisits).mean;
      md << "| " << s << " | " << present;
      for (int k = 0; k < 5; ++k) {
        md << " | " << meanSdText(level_times[k]);
        if (missed[k]) md << " (" << missed[k] << " not reached)";
      }
      md << " | " << meanSdText(path) << " | " << meanSdText(speed, "%.2f") << " | " << completed << "/" << present
         << " | " << meanSdText(revisits, "%.1f") << " | " << fmt("%.1f", eval::median(dec_median)) << " / "
         << fmt("%.0f", *std::max_element(dec_max.begin(), dec_max.end())) << " |\n";
    }
    eval::writeCoverageBands(bands, "coverage of the reachable floor: " + world.name + " (" + profile + " profile)",
                             out + "/coverage_" + world.file_key + ".png");
    // tsppc against each baseline, paired by seed.
    auto mean95 = [&](const std::string& s) {
      std::vector<double> v;
      for (const auto& [seed, t] : t95[s]) v.push_back(t);
      return eval::meanSd(v).mean;
    };
    auto paired = [&](const std::string& b) {
      std::vector<double> x, y;
      for (const auto& [seed, t] : t95["tsppc"])
        if (t95[b].count(seed)) {
          x.push_back(t);
          y.push_back(t95[b][seed]);
        }
      return eval::pairedDifference(x, y);
    };
    if (t95.count("tsppc") && t95.size() > 1) {
      md << "\nTime to 95 %, tsppc − baseline, paired by seed (mean, 95 % confidence interval):\n\n";
      md << "| baseline | mean 95 % [s] | tsppc − baseline [s] | 95 % CI [s] | relative |\n|---|---|---|---|---|\n";
      std::string best;
      for (const std::string& s : strategies) {
        if (s == "tsppc" || !t95.count(s)) continue;
        const eval::PairedDifference d = paired(s);
        md << "| " << s << " | " << fmt("%.0f", mean95(s)) << " | " << fmt("%+.0f", d.mean) << " | ["
           << fmt("%.0f", d.low) << ", " << fmt("%.0f", d.high) << "] | "
           << fmt("%+.0f %%", 100.0 * (mean95("tsppc") - mean95(s)) / std::max(1e-9, mean95(s))) << " |\n";
        if (best.empty() || mean95(s) < mean95(best)) best = s;
      }
      const eval::PairedDifference d = paired(best);
      const double rel = (mean95("tsppc") - mean95(best)) / std::max(1e-9, mean95(best));
      const bool sooner = rel <= -0.15 && d.n >= 2 && d.high < 0.0;  // one pair has no interval
      const bool vs_frontier = !t95.count("frontier") || mean95("tsppc") <= mean95("frontier");
      verdicts << "| " << world.name << " | " << best << " | " << fmt("%+.0f %%", 100.0 * rel) << " ["
               << fmt("%.0f", d.low) << ", " << fmt("%.0f", d.high) << "] s | " << (sooner ? "yes" : "**no**") << " | "
               << (vs_frontier ? "yes" : "**no**") << " | ";
      if (mean_revisits.count("fael"))
        verdicts << fmt("%.1f", mean_revisits["tsppc"]) << " vs " << fmt("%.1f", mean_revisits["fael"]) << " "
                 << (mean_revisits["tsppc"] < mean_revisits["fael"] ? "yes" : "**no**");
      else
        verdicts << "–";
      verdicts << " |\n";
    }
    md << "\n![coverage](coverage_" << world.file_key << ".png)\n\n";
  }
  if (!verdicts.str().empty())
    md << "## The targets (issue: 95 % at least 15 % sooner than the best baseline with the CI below zero; never "
          "slower than frontier; fewer room revisits than fael)\n\n"
       << "| world | best baseline | tsppc vs it at 95 % [CI of the difference] | ≥ 15 % sooner, CI < 0 | not slower "
          "than frontier | revisits tsppc vs fael, fewer |\n|---|---|---|---|---|---|\n"
       << verdicts.str() << "\n";
  std::ofstream(out + "/results.md") << md.str();
  std::printf("wrote %s/results.md, coverage_WORLD.csv and coverage_WORLD.png per world, runs/ (each run's report)\n",
              out.c_str());
  return 0;
}

}  // namespace

/// This process's resident and peak resident memory [MB] (/proc/self/status).
std::pair<double, double> residentMb() {
  std::ifstream f("/proc/self/status");
  std::string line;
  double rss = std::nan(""), hwm = std::nan("");
  while (std::getline(f, line)) {
    if (line.rfind("VmRSS:", 0) == 0) rss = std::strtod(line.c_str() + 6, nullptr) / 1024.0;
    if (line.rfind("VmHWM:", 0) == 0) hwm = std::strtod(line.c_str() + 6, nullptr) / 1024.0;
  }
  return {rss, hwm};
}

/// Bytes under `dir` (0 when absent).
double directoryBytes(const std::string& dir) {
  std::error_code ec;
  double n = 0.0;
  if (!fs::exists(dir, ec)) return 0.0;
  for (const auto& e : fs::recursive_directory_iterator(dir, ec))
    if (e.is_regular_file(ec)) n += static_cast<double>(e.file_size(ec));
  return n;
}

/// `bench soak`: find-and-fetch missions back to back in this one process
/// (issue #34's soak), until --hours of simulated time have passed. A
/// sampler thread reads this process's resident memory once a second of
/// wall time; it only observes (the missions decide on simulated time).
int benchSoak(const CliArgs& a) {
  const double hours = a.getDouble("--hours", 6.0, 1e-3, 1000.0);
  const std::string world = a.get("--world", "office");
  const std::string out = a.get("--out", "out/soak");
  const bool keep = a.flag("--keep-reports");
  const int first_seed = a.getInt("--first-seed", 1, 0, 1 << 29);
  fs::create_directories(out);
  auto specFor = [&](int seed) {
    if (world == "office" || world == "terminal")
      return "gen:" + world + "?seed=" + std::to_string(seed) + "&trolleys=4";
    return world;
  };
  std::vector<std::string> extra;
  for (const std::string& kv : a.all("--set")) {
    extra.push_back("--set");
    extra.push_back(kv);
  }
  if (a.has("--tree")) {
    extra.push_back("--tree");
    extra.push_back(a.get("--tree"));
  }
  std::ofstream csv(out + "/soak.csv");
  std::ofstream samples_csv(out + "/soak_memory.csv");
  if (!csv || !samples_csv) throw InputError(out, "cannot write soak.csv / soak_memory.csv");
  csv << "mission,seed,outcome,trolleys_collected,trolleys_reachable,trolleys_total,collisions,mission_sim_s,sim_hours,"
         "wall_s,rss_mb,peak_in_mission_mb,hwm_mb,map_mb,journal_mb\n";
  samples_csv << "wall_s,mission,rss_mb\n";

  // The sampler: once a second, the resident memory, into soak_memory.csv.
  const auto t0 = std::chrono::steady_clock::now();
  auto wallNow = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  std::mutex mu;
  std::condition_variable cv;
  bool stop = false;
  int mission_now = 0;
  double peak_now = 0.0;
  std::thread sampler([&] {
    std::unique_lock<std::mutex> lock(mu);
    while (!stop) {
      const double rss = residentMb().first;
      peak_now = std::max(peak_now, rss);
      samples_csv << fmt("%.1f", wallNow()) << "," << mission_now << "," << fmt("%.1f", rss) << "\n";
      cv.wait_for(lock, std::chrono::seconds(1), [&] { return stop; });
    }
  });
  // Stopped and joined however this function leaves (a mission's bad input throws).
  struct StopSampler {
    std::mutex& mu;
    std::condition_variable& cv;
    bool& stop;
    std::thread& sampler;
    ~StopSampler() {
      {
        std::lock_guard<std::mutex> lock(mu);
        stop = true;
      }
      cv.notify_all();
      sampler.join();
    }
  } stop_sampler{mu, cv, stop, sampler};
  struct Row {
    double sim_hours, rss, peak, map_mb;
  };
  std::vector<Row> rows;
  double sim_total = 0.0;
  int k = 0, failed = 0;
  std::printf("bench soak: %s missions back to back in one process until %.2f h of simulated time; writing %s\n",
              world.c_str(), hours, out.c_str());
  const auto start_mem = residentMb();
  std::printf("  before the first mission: %.0f MB resident\n", start_mem.first);
  while (sim_total < hours * 3600.0) {
    ++k;
    {
      std::lock_guard<std::mutex> lock(mu);
      mission_now = k;
      peak_now = 0.0;
    }
    const int seed = first_seed + k - 1;
    const std::string dir = out + "/missions/" + std::to_string(k);
    std::vector<std::string> args{"--world", specFor(seed), "--seed",  std::to_string(seed),
                                  "--out",   dir,           "--quiet", "--force"};
    args.insert(args.end(), extra.begin(), extra.end());
    // The mission's own lines go to standard output as usual; the soak's
    // line per mission follows them.
    const int rc = runMission(args);
    const std::string js = readText(dir + "/summary.json");
    if (js.empty()) throw InputError(dir, "the mission wrote no summary.json (exit " + std::to_string(rc) + ")");
    const std::string outcome = jsonText(js, "outcome");
    const double sim = jsonNumber(js, "sim_time_s");
    if (!(sim > 0.0)) throw InputError(dir + "/summary.json", "no sim_time_s");
    if (outcome == "aborted") {
      std::printf("bench soak: stopped (the mission was interrupted)\n");
      break;
    }
    failed += outcome != "complete";
    sim_total += sim;
    const auto [rss, hwm] = residentMb();
    double peak;
    {
      std::lock_guard<std::mutex> lock(mu);
      peak = std::max(peak_now, rss);
    }
    const double map_mb = directoryBytes(dir + "/map") / 1e6, journal_mb = directoryBytes(dir + "/journal") / 1e6;
    const double collected = jsonNumber(js, "trolleys_collected"), reachable = jsonNumber(js, "trolleys_reachable"),
                 total = jsonNumber(js, "trolleys_total");
    csv << k << "," << seed << "," << outcome << "," << collected << "," << reachable << "," << total << ","
        << jsonNumber(js, "collisions") << "," << fmt("%.1f", sim) << "," << fmt("%.3f", sim_total / 3600.0) << ","
        << fmt("%.1f", wallNow()) << "," << fmt("%.1f", rss) << "," << fmt("%.1f", peak) << "," << fmt("%.1f", hwm)
        << "," << fmt("%.2f", map_mb) << "," << fmt("%.2f", journal_mb) << "\n";
    csv.flush();
    rows.push_back({sim_total / 3600.0, rss, peak, map_mb});
    std::printf(
        "[soak %d] seed %d: %s, %d/%d trolleys (%d reachable), %.0f s simulated; %.2f of %.2f h; %.0f MB "
        "resident after it (%.0f MB at most during it, %.0f MB peak so far); map %.1f MB; %.0f s wall\n",
        k, seed, outcome.c_str(), static_cast<int>(collected), static_cast<int>(total), static_cast<int>(reachable),
        sim, sim_total / 3600.0, hours, rss, peak, hwm, map_mb, wallNow());
    std::fflush(stdout);
    // The first and the last mission's reports are kept (--keep-reports: all).
    if (!keep && k > 2) {
      std::error_code ec;
      fs::remove_all(out + "/missions/" + std::to_string(k - 1), ec);
    }
  }
  if (rows.empty()) return 1;
  // The growth: resident memory after each mission, in MB per simulated
  // hour over the second half of the missions (least squares).
  auto slope = [&](size_t from) {
    double n = 0, sx = 0, sy = 0, sxx = 0, sxy = 0;
    for (size_t i = from; i < rows.size(); ++i) {
      n += 1;
      sx += rows[i].sim_hours;
      sy += rows[i].rss;
      sxx += rows[i].sim_hours * rows[i].sim_hours;
      sxy += rows[i].sim_hours * rows[i].rss;
    }
    const double d = n * sxx - sx * sx;
    return n >= 2 && d > 0 ? (n * sxy - sx * sy) / d : std::nan("");
  };
  const double first_half = slope(0), second_half = slope(rows.size() / 2);
  eval::LineSeries after{"after a mission", {}}, during{"most during one", {}}, map{"saved map", {}};
  for (const Row& r : rows) {
    after.points.push_back({r.sim_hours, r.rss});
    during.points.push_back({r.sim_hours, r.peak});
    map.points.push_back({r.sim_hours, r.map_mb});
  }
  eval::writeLinePlot({after, during, map},
                      "bench soak: " + world + ", " + std::to_string(rows.size()) + " missions in one process",
                      "simulated time [h]", "memory [MB]", out + "/soak.png");
  std::printf(
      "bench soak: %zu missions (%d not complete), %.2f h simulated in %.0f s wall; resident %.0f MB before, %.0f MB "
      "after the first, %.0f MB at the end, peak %.0f MB; growth %.1f MB/h over all missions, %.1f MB/h over the "
      "second half\nwrote %s/soak.csv, soak_memory.csv, soak.png\n",
      rows.size(), failed, sim_total / 3600.0, wallNow(), start_mem.first, rows.front().rss, rows.back().rss,
      residentMb().second, first_half, second_half, out.c_str());
  return 0;
}

int runBenchCommand(const std::vector<std::string>& args) {
  static const CommandGroup group{
      "bench",
      "Benchmarks made of whole missions in the built-in simulator.",
      {{CommandSpec{
            "bench explore",
            "",
            "explore-only missions per world, strategy and seed: coverage curves (Fig. 7) and tables",
            "Runs `trolleybot run` with an explore-only tree for each world, strategy\n"
            "(skills.targets.strategy) and seed, --jobs at a time, each in its own process and\n"
            "directory (DIR/runs/WORLD/STRATEGY/seed_K, with the run's usual report and run.log).\n"
            "A run already done is not run again: a stopped bench goes on where it stopped (with\n"
            "the same settings; other settings are refused). Writes DIR/coverage_WORLD.csv\n"
            "(time,coverage,strategy,seed, one row per simulated second), DIR/coverage_WORLD.png\n"
            "(mean coverage per strategy with a +-1 sd band) and DIR/results.md (times to\n"
            "50/80/90/95/99 % coverage, path, speed, completion, room revisits, decision time,\n"
            "tsppc against each baseline paired by seed with a 95 % confidence interval).\n"
            "WORLD: office and terminal (generated with the seed), ipa:NAME (the floor plan\n"
            "../shared/data/floorplans/ipa/NAME_furnitures.png at 0.05 m; TROLLEYBOT_DATA sets the\n"
            "data folder), or a world file. Every run gets world_model.frontiers.near_only=false\n"
            "(the paper's frontiers, proposals off as in Sec. V-B); --profile fast also halves the\n"
            "LiDAR's beams and columns.",
            0,
            0,
            {{"--worlds", "LIST",
              "comma-separated (default office,terminal,ipa:Freiburg52_scan,ipa:lab_b_scan,"
              "ipa:Freiburg79_scan,ipa:lab_c_scan)"},
             {"--seeds", "SEEDS", "1-10, 1,3,5 or 1-3,7 for every world (default 1-10 for office, 1-5 else)"},
             {"--strategies", "LIST", "all (default) or some of tsppc,frontier,explore_lite,greedy_seg,fael"},
             {"--profile", "NAME", "default (the LiDAR at its full resolution) or fast (half its beams and columns)"},
             {"--out", "DIR", "output directory (default out/bench_explore)"},
             {"--jobs", "J", "missions run side by side (default 1)"},
             {"--max-sim-time", "S", "each mission's time limit (default: run's)"},
             {"--tree", "FILE.xml", "one tree for every strategy (default: each strategy's, docs/exploration.md)"},
             {"--set", "KEY=VALUE", "a parameter for every run (repeatable)", true},
             {"--quiet", "", "no line per finished run"},
             {"--no-run", "", "run nothing: the tables and curves of the runs done so far"}}},
        &benchExplore},
       {CommandSpec{"bench soak",
                    "",
                    "find-and-fetch missions back to back in one process: memory and map size over time",
                    "Runs `trolleybot run` missions one after the other in this process (seeds --first-seed, +1,\n"
                    "each in DIR/missions/K; the first and the last reports are kept) until --hours of\n"
                    "simulated time have passed: issue #34's soak. Writes DIR/soak.csv (per mission: outcome,\n"
                    "trolleys, simulated time, resident memory after it and at most during it, the peak so\n"
                    "far, the saved map's and the journal's size), DIR/soak_memory.csv (the resident memory\n"
                    "once a second of wall time) and DIR/soak.png, and prints the memory's growth per\n"
                    "simulated hour over all missions and over the second half. WORLD: office or terminal\n"
                    "(generated with each mission's seed) or one world for every mission.",
                    0,
                    0,
                    {{"--hours", "H", "simulated hours to run (default 6)"},
                     {"--world", "WORLD", "office (default), terminal, or a world"},
                     {"--out", "DIR", "output directory (default out/soak)"},
                     {"--tree", "FILE.xml", "the mission tree (default run's)"},
                     {"--set", "KEY=VALUE", "a parameter for every mission (repeatable)", true},
                     {"--first-seed", "K", "the first mission's seed (default 1)"},
                     {"--keep-reports", "", "keep every mission's report"}}},
        &benchSoak}},
      ""};
  return group.run(args);
}

}  // namespace trolleybot::apps
