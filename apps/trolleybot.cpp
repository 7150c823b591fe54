// trolleybot: the command-line entry point. Bad input (a world, tree,
// parameter file or command line) is reported as one line
// "trolleybot <command>: error: <where>: <what>" with exit code 2; a failure
// at run time (a file that cannot be written) exits 1; a bug in trolleybot
// itself is reported as an internal error, exit 70.

#include <malloc.h>
#include <cstdio>
#include <exception>
#include <iostream>
#include <new>
#include <string>
#include <vector>

#include "apps/bench_commands.h"
#include "apps/bt_commands.h"
#include "apps/cli_args.h"
#include "apps/eval_commands.h"
#include "apps/map_commands.h"
#include "apps/params.h"
#include "apps/plan_commands.h"
#include "apps/run_command.h"
#include "apps/sim_commands.h"
#include "apps/tsp_commands.h"
#include "bt/factory.h"
#include "bt/script.h"
#include "common/errors.h"

#ifndef TROLLEYBOT_VERSION
#define TROLLEYBOT_VERSION "unknown"
#endif

namespace {

const char* kHelp =
    "usage: trolleybot <command> [options]\n"
    "\n"
    "A behavior-tree mission stack for robots that explore unknown buildings and\n"
    "collect trolleys (after Gao et al., Task-Oriented Environment Partitioning).\n"
    "\n"
    "commands:\n"
    "  run                 the find-and-fetch mission in the built-in simulator, with its report\n"
    "  demo                the simulator demo: an oracle sweep with the hybrid map's stages\n"
    "  sim                 the simulator: render, scan, export, sweep\n"
    "  bt                  the behavior-tree engine: run any tree, print the node palette\n"
    "  tsp                 the TSP-PC solver on TSPLIB SOP files: solve, bench\n"
    "  eval                evaluations against the simulator's ground truth: segmentation, rooms, layout, objects\n"
    "  plan                plan one path (Hybrid A*) on a world's ground-truth obstacles\n"
    "  map                 the hybrid map along the simulator's oracle sweep, every layer drawn\n"
    "  params              print the built-in parameters as a commented parameter file\n"
    "  bench               benchmarks of whole missions: explore (strategies against the baselines, Fig. 7)\n"
    "\n"
    "options:\n"
    "  --help, -h          print this help\n"
    "  --version           print the version\n"
    "\n"
    "trolleybot <command> --help lists each command's subcommands, options and what it writes.\n";

int runParams(const std::vector<std::string>& args) {
  using namespace trolleybot::apps;
  static const CommandSpec spec{"params",
                                "",
                                "print the built-in parameters as a commented parameter file",
                                "Every option with its default, unit and meaning (config/params.yaml is this text).\n"
                                "Redirect it to a file, edit it and pass it with --params FILE.",
                                0,
                                0,
                                {}};
  if (printHelpIfAsked(spec, args)) return 0;
  const CliArgs a(spec, args);
  writeDefaultParams(std::cout);
  return 0;
}

/// "trolleybot sim render" from the arguments, for error messages.
std::string commandName(const std::vector<std::string>& args) {
  std::string name = "trolleybot";
  if (args.empty()) return name;
  name += " " + args[0];
  const bool group = args[0] == "sim" || args[0] == "bt" || args[0] == "tsp" || args[0] == "eval" || args[0] == "bench";
  if (group && args.size() > 1 && !args[1].empty() && args[1][0] != '-') name += " " + args[1];
  return name;
}

}  // namespace

int main(int argc, char** argv) {
  // The allocator keeps what it has: the mapper's layout allocates and
  // frees grids of a million cells every second, and glibc gave them back
  // to the kernel each time (large blocks mmapped, a thread's arena
  // trimmed), so the next layout faulted every page in again (twice the CPU
  // of a terminal's layout on a worker). Peak memory stays resident
  // instead (a few hundred MB at most).
  mallopt(M_MMAP_THRESHOLD, 256 << 20);
  mallopt(M_TRIM_THRESHOLD, 512 << 20);
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) {
    std::fputs(kHelp, stderr);
    return 2;
  }
  if (args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    std::fputs(kHelp, stdout);
    return 0;
  }
  if (args[0] == "--version") {
    std::printf("trolleybot %s\n", TROLLEYBOT_VERSION);
    return 0;
  }
  const std::string cmd = args[0];
  const std::string name = commandName(args);
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  try {
    if (cmd == "sim") return trolleybot::apps::runSimCommand(rest);
    if (cmd == "tsp") return trolleybot::apps::runTspCommand(rest);
    if (cmd == "bt") return trolleybot::apps::runBtCommand(rest);
    if (cmd == "eval") return trolleybot::apps::runEvalCommand(rest);
    if (cmd == "demo") return trolleybot::apps::runDemo(rest);
    if (cmd == "params") return runParams(rest);
    if (cmd == "plan") return trolleybot::apps::runPlanCommand(rest);
    if (cmd == "map") return trolleybot::apps::runMapCommand(rest);
    if (cmd == "run") return trolleybot::apps::runMission(rest);
    if (cmd == "bench") return trolleybot::apps::runBenchCommand(rest);
    std::fprintf(stderr, "trolleybot: error: unknown command '%s'; see trolleybot --help\n", cmd.c_str());
    return 2;
  } catch (const trolleybot::InputError& e) {
    std::fprintf(stderr, "%s: error: %s\n", name.c_str(), e.what());
    return 2;
  } catch (const trolleybot::bt::TreeLoadError& e) {
    for (const std::string& d : e.defects) std::fprintf(stderr, "%s: error: %s\n", name.c_str(), d.c_str());
    return 2;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "%s: error: out of memory\n", name.c_str());
    return 1;
  } catch (const std::logic_error& e) {
    // A broken invariant: a bug in trolleybot, not the user's input.
    std::fprintf(stderr, "%s: internal error (please report it): %s\n", name.c_str(), e.what());
    return 70;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", name.c_str(), e.what());
    return 1;
  }
}
