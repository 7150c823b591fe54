// trolleybot: the command-line entry point. Every subcommand reports bad input
// as one line naming the file, line or key, and exits with code 2.

#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "apps/bt_commands.h"
#include "apps/eval_commands.h"
#include "apps/sim_commands.h"
#include "apps/tsp_commands.h"
#include "common/errors.h"

namespace {

const char* kHelp =
    "usage: trolleybot <command> [options]\n"
    "\n"
    "A behavior-tree mission stack for robots that explore unknown buildings and\n"
    "collect trolleys (after Gao et al., Task-Oriented Environment Partitioning).\n"
    "\n"
    "commands:\n"
    "  demo [--world WORLD] [--out DIR]    the main job in the built-in simulator, with its report\n"
    "  sim ...                             the simulator: render, scan, export, sweep (trolleybot sim --help)\n"
    "  bt ...                              the behavior-tree engine: run any tree, print the palette (trolleybot bt --help)\n"
    "  eval segmentation ...               cloud segmentation quality against the simulator's labels\n"
    "  tsp ...                             the TSP-PC solver on TSPLIB SOP files: solve, bench (trolleybot tsp --help)\n"
    "\n"
    "trolleybot <command> --help tells more.\n";

}  // namespace

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) {
    std::fputs(kHelp, stderr);
    return 2;
  }
  if (args[0] == "--help" || args[0] == "-h" || args[0] == "help") {
    std::fputs(kHelp, stdout);
    return 0;
  }
  const std::string cmd = args[0];
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  try {
    if (cmd == "sim") return trolleybot::apps::runSimCommand(rest);
    if (cmd == "tsp") return trolleybot::apps::runTspCommand(rest);
    if (cmd == "bt") return trolleybot::apps::runBtCommand(rest);
    if (cmd == "eval") return trolleybot::apps::runEvalCommand(rest);
    if (cmd == "demo") {
      if (!rest.empty() && (rest[0] == "--help" || rest[0] == "-h")) {
        std::puts("usage: trolleybot demo [--world WORLD] [--out DIR] [--seconds S] [--params FILE] [--set K=V]\n"
                  "Runs the simulator demo on WORLD (default gen:office?seed=1&trolleys=4) and writes\n"
                  "world.png, scan.png, sweep.png, coverage.png and report.md to DIR (default out/demo).");
        return 0;
      }
      return trolleybot::apps::runDemo(rest);
    }
    std::fprintf(stderr, "trolleybot: unknown command '%s'\n%s", cmd.c_str(), kHelp);
    return 2;
  } catch (const trolleybot::InputError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
}
