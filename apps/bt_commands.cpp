#include "apps/bt_commands.h"

#include <cstdio>
#include <memory>

#include "apps/cli_args.h"
#include "bt/factory.h"
#include "bt/loggers.h"

namespace trolleybot::apps {

namespace {

const char* kBtHelp =
    "usage: trolleybot bt <command> [options]\n"
    "\n"
    "The behavior-tree engine (BehaviorTree.CPP v4 XML and semantics).\n"
    "\n"
    "commands:\n"
    "  run FILE.xml [--tree ID] [--max-ticks N] [--tick-ms MS] [--trace] [--log FILE.btlog]\n"
    "      Loads a tree of built-in nodes and ticks it on a simulated clock (advanced by MS,\n"
    "      default 10, after every RUNNING tick) until it is no longer RUNNING or N ticks\n"
    "      (default 10000) pass. --trace prints every transition as '[time] path: OLD -> NEW'.\n"
    "      Then prints 'status: SUCCESS|FAILURE|RUNNING', 'ticks: N' and the root blackboard\n"
    "      as one JSON line 'blackboard: {...}'. Exit 0 on SUCCESS, 1 on FAILURE or still\n"
    "      RUNNING (or an exception in a node), 2 on a load error. --log writes a Groot2 .btlog.\n"
    "  models\n"
    "      Prints the TreeNodesModel XML of every registered node (a palette for Groot2).\n";

}  // namespace

int runBtCommand(const std::vector<std::string>& args) {
  if (auto code = helpRequested(args, kBtHelp)) return *code;
  const std::string cmd = args[0];
  const std::vector<std::string> rest(args.begin() + 1, args.end());
  bt::BehaviorTreeFactory factory;
  if (cmd == "models") {
    CliArgs a(rest, {}, {});
    std::fputs(factory.treeNodesModelXml(true).c_str(), stdout);
    return 0;
  }
  if (cmd != "run") throw InputError("trolleybot bt", "unknown command '" + cmd + "' (see trolleybot bt --help)");
  CliArgs a(rest, {"--tree", "--max-ticks", "--tick-ms", "--log"}, {"--trace"});
  if (a.positional().size() != 1) throw InputError("trolleybot bt run", "expects one FILE.xml");
  const int max_ticks = a.getInt("--max-ticks", 10000, 1, 1000000000);
  const double tick_ms = a.getDouble("--tick-ms", 10.0, 0.0, 1e9);
  SimClock clock;
  bt::Tree tree;
  try {
    tree = factory.createTreeFromFile(a.positional()[0], a.get("--tree"), nullptr, &clock);
  } catch (const bt::TreeLoadError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  }
  std::unique_ptr<bt::ConsoleLogger> console;
  if (a.flag("--trace")) console = std::make_unique<bt::ConsoleLogger>(tree, stdout);
  std::unique_ptr<bt::FileLogger2> file_log;
  if (a.has("--log")) {
    try {
      file_log = std::make_unique<bt::FileLogger2>(tree, a.get("--log"));
    } catch (const std::exception& e) {
      throw InputError("--log", e.what());
    }
  }
  bt::NodeStatus status = bt::NodeStatus::IDLE;
  int ticks = 0;
  int code = 1;
  try {
    while (ticks < max_ticks) {
      status = tree.tickOnce();
      ++ticks;
      if (status != bt::NodeStatus::RUNNING) break;
      if (tree.context().wake_up) {  // a node handed the flow back: tick again at once
        tree.context().wake_up = false;
        continue;
      }
      clock.advance(tick_ms / 1000.0);
    }
    code = status == bt::NodeStatus::SUCCESS ? 0 : 1;
  } catch (const bt::NodeExecutionError& e) {
    std::fprintf(stderr, "error: exception in %s\n", e.what());
    status = bt::NodeStatus::FAILURE;
    code = 1;
  }
  if (file_log) file_log->flush();
  std::printf("status: %s\n", bt::toStr(status));
  std::printf("ticks: %d\n", ticks);
  std::printf("blackboard: %s\n", tree.rootBlackboard()->toJson().c_str());
  return code;
}

}  // namespace trolleybot::apps
