#include "apps/tsp_commands.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "apps/cli_args.h"
#include "common/text.h"
#include "skills/tsp_pc_solver.h"
#include "skills/tsplib_sop.h"

namespace trolleybot::apps {

namespace {

skills::TspPcOptions optionsFrom(const CliArgs& a) {
  skills::TspPcOptions o;
  // The command line is for measuring the solver: a wall-clock budget, with
  // the kick count unbounded unless --kicks is given.
  o.time_limit = a.getDouble("--time", 1.0, 0.0, 3600.0);
  o.max_iterations = a.has("--kicks") ? a.getInt("--kicks", 0, 0, 2000000000) : -1;
  if (a.has("--kicks") && !a.has("--time")) o.time_limit = 0.0;
  o.seed = static_cast<uint64_t>(a.getInt("--seed", 1, 0, 1 << 30));
  return o;
}

const char* statusName(const skills::TspPcResult& r) {
  switch (r.status) {
    case skills::TspPcResult::Status::kOptimal: return "optimal";
    case skills::TspPcResult::Status::kFeasible: return "feasible";
    default: return "infeasible";
  }
}

std::map<std::string, double> readBestKnown(const std::string& dir) {
  std::map<std::string, double> out;
  std::ifstream f(dir + "/best_known.tsv");
  std::string line;
  int line_no = 0;
  while (std::getline(f, line)) {
    ++line_no;
    if (line_no == 1 || line.empty()) continue;  // header
    std::istringstream ls(line);
    std::string name, best;
    std::getline(ls, name, '\t');
    std::getline(ls, best, '\t');
    try {
      out[name] = std::stod(best);
    } catch (...) {
      throw InputError(sourceLocation(dir + "/best_known.tsv", line_no),
                       "expected a best-known cost, got '" + best + "'");
    }
  }
  return out;
}

int tspSolve(const CliArgs& a) {
  const skills::TspPcSolver solver(optionsFrom(a));
  const skills::SopProblem p = skills::readTsplibSop(a.positional()[0]);
  const skills::TspPcResult r = solver.solve(p);
  std::printf("instance: %s\nn: %d\nstatus: %s\n", p.name.c_str(), p.n, statusName(r));
  if (!r.feasible()) {
    std::printf("reason: %s\n", r.reason.c_str());
    return 1;
  }
  std::printf("cost: %.0f\nseconds: %.3f\niterations: %lld\ntour:", r.cost, r.seconds,
              static_cast<long long>(r.iterations));
  for (int x : r.tour) std::printf(" %d", x + 1);
  std::printf("\n");
  return 0;
}

int tspBench(const CliArgs& a) {
  const skills::TspPcSolver solver(optionsFrom(a));
  const std::string dir = a.positional()[0];
  if (!std::filesystem::is_directory(dir)) throw InputError(dir, "not a directory");
  const auto best = readBestKnown(dir);
  std::vector<std::string> files;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".sop") files.push_back(e.path().string());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw InputError(dir, "no .sop files");
  std::printf("%-12s %5s %10s %10s %8s %8s %s\n", "instance", "n", "cost", "best", "gap%", "seconds", "status");
  double gap_sum = 0.0;
  int gaps = 0, at_best = 0;
  for (const auto& f : files) {
    const skills::SopProblem p = skills::readTsplibSop(f);
    const skills::TspPcResult r = solver.solve(p);
    const std::string name = std::filesystem::path(f).stem().string();
    const auto it = best.find(name);
    double gap = std::nan("");
    if (it != best.end() && r.feasible()) {
      gap = 100.0 * (r.cost - it->second) / it->second;
      gap_sum += gap;
      ++gaps;
      at_best += r.cost <= it->second + 1e-9;
    }
    std::printf("%-12s %5d %10.0f %10.0f %8.2f %8.3f %s\n", name.c_str(), p.n, r.cost,
                it == best.end() ? std::nan("") : it->second, gap, r.seconds, statusName(r));
    std::fflush(stdout);
  }
  std::printf("mean gap: %.2f %% over %s (%d at best known)\n", gaps ? gap_sum / gaps : 0.0,
              countOf(gaps, "instance").c_str(), at_best);
  return 0;
}

}  // namespace

int runTspCommand(const std::vector<std::string>& args) {
  const std::vector<OptionDoc> budget{
      {"--time", "S", "wall-clock seconds per instance (default 1); instances of at most 18 nodes are solved exactly"},
      {"--kicks", "N", "stop after N kicks of the local search instead (reproducible; with --time, whichever first)"},
      {"--seed", "K", "random seed (default 1)"}};
  static const CommandGroup group{
      "tsp",
      "The TSP-PC (sequential ordering) solver that orders the mission's targets.",
      {{CommandSpec{"tsp solve", "FILE.sop", "solve one TSPLIB SOP instance",
                    "Prints 'instance:', 'n:', 'status: optimal|feasible|infeasible', 'cost: C', 'seconds:',\n"
                    "'iterations:' and 'tour:' (1-based TSPLIB node numbers). Exit 1 when infeasible.",
                    1, 1, budget},
        &tspSolve},
       {CommandSpec{"tsp bench", "DIR", "solve every *.sop in DIR against DIR/best_known.tsv",
                    "One row per instance (instance, n, cost, best known, gap %, seconds, status), then the\n"
                    "mean gap.",
                    1, 1, budget},
        &tspBench}},
      ""};
  return group.run(args);
}

}  // namespace trolleybot::apps
