#include "apps/bt_commands.h"

#include <cstdio>
#include <memory>

#include "apps/cli_args.h"
#include "bt/factory.h"
#include "bt/loggers.h"
#include "nodes/mission_nodes.h"

namespace trolleybot::apps {

namespace {

int btModels(const CliArgs& a) {
  bt::BehaviorTreeFactory factory;
  nodes::registerMissionNodes(factory, nullptr);
  std::fputs(factory.treeNodesModelXml(!a.flag("--mission")).c_str(), stdout);
  return 0;
}

/// Loads each tree against the mission's palette (built-in and mission
/// nodes) without running it: unknown nodes, missing or misspelt ports, bad
/// remaps, missing subtrees and ports reading entries nothing wrote are load
/// errors with the file and line, one line each (exit 2 when any tree has one).
int btCheck(const CliArgs& a) {
  bt::BehaviorTreeFactory factory;
  nodes::registerMissionNodes(factory, nullptr);
  bool failed = false;
  for (const std::string& path : a.positional()) {
    // What the caller provides: a mission's inputs, a subtree's remapped ports.
    auto inputs = nodes::missionBlackboard(nodes::MissionInputs{});  // {dock}
    for (const std::string& key : a.all("--input"))
      inputs->set(bt::blackboardKey(key, "").value_or(key), bt::Any());  // of no known type
    try {
      bt::Tree tree = factory.createTreeFromFile(path, a.get("--tree"), inputs);
      std::printf("ok: %s (main tree %s, %zu nodes)\n", path.c_str(), tree.mainTreeID().c_str(), tree.nodes().size());
      std::fflush(stdout);  // in order with the errors on stderr
    } catch (const bt::TreeLoadError& e) {
      for (const std::string& d : e.defects) std::fprintf(stderr, "trolleybot bt check: error: %s\n", d.c_str());
      failed = true;
    }
  }
  return failed ? 2 : 0;
}

int btRun(const CliArgs& a) {
  bt::BehaviorTreeFactory factory;
  const int max_ticks = a.getInt("--max-ticks", 10000, 1, 1000000000);
  const double tick_ms = a.getDouble("--tick-ms", 10.0, 0.0, 1e9);
  if (a.has("--log")) prepareOutputFile("--log", a.get("--log"), {".btlog"});
  SimClock clock;
  bt::Tree tree = factory.createTreeFromFile(a.positional()[0], a.get("--tree"), nullptr, &clock);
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
    std::fprintf(stderr, "trolleybot bt run: error: exception in %s\n", e.what());
    status = bt::NodeStatus::FAILURE;
    code = 1;
  }
  if (file_log) file_log->flush();
  std::printf("status: %s\n", bt::toStr(status));
  std::printf("ticks: %d\n", ticks);
  std::printf("blackboard: %s\n", tree.rootBlackboard()->toJson().c_str());
  return code;
}

}  // namespace

int runBtCommand(const std::vector<std::string>& args) {
  static const CommandGroup group{
      "bt",
      "The behavior-tree engine (BehaviorTree.CPP v4 XML and semantics).",
      {{CommandSpec{"bt run",
                    "FILE.xml",
                    "load a tree of built-in nodes and tick it on a simulated clock",
                    "Ticks the tree, advancing the simulated clock by MS after every RUNNING tick, until it\n"
                    "is no longer RUNNING or N ticks pass. Prints 'status: SUCCESS|FAILURE|RUNNING',\n"
                    "'ticks: N' and the root blackboard as one JSON line 'blackboard: {...}'.\n"
                    "Exit 0 on SUCCESS, 1 on FAILURE, still RUNNING or an exception in a node, 2 on a\n"
                    "load error (file, line, node path). --log writes a Groot2 .btlog file.",
                    1,
                    1,
                    {{"--tree", "ID", "the tree to run (default: main_tree_to_execute, or the only tree)"},
                     {"--max-ticks", "N", "stop after N ticks (default 10000)"},
                     {"--tick-ms", "MS", "simulated milliseconds between ticks (default 10)"},
                     {"--trace", "", "print every transition as '[time] path: OLD -> NEW'"},
                     {"--log", "FILE.btlog", "write the transitions for Groot2"}}},
        &btRun},
       {CommandSpec{"bt models",
                    "",
                    "print the TreeNodesModel XML of every registered node",
                    "The palette Groot2 reads: every node ID with its ports, types, defaults and\n"
                    "descriptions, on standard output — the built-in nodes and the mission's\n"
                    "(trees/trolleybot_nodes.xml is the output of --mission).",
                    0,
                    0,
                    {{"--mission", "", "only the mission's nodes (the Groot2 palette of trees/)"}}},
        &btModels},
       {CommandSpec{"bt check",
                    "TREE.xml...",
                    "validate trees against the mission's node palette without moving a robot",
                    "Loads each tree with every built-in and mission node registered and reports the first\n"
                    "problem of each — an unknown node, a missing or misspelt port, a value its port does\n"
                    "not allow, a missing subtree or include — as 'file:line: node path: what' (exit 2);\n"
                    "then every port reading a blackboard entry nothing writes before it and every SubTree\n"
                    "remap the subtree does not use, one line each. Prints 'ok: FILE (main tree ID, N\n"
                    "nodes)' for a tree that loads. The mission's own inputs ({dock}) count as written;\n"
                    "a subtree file checked alone reads its ports from the caller: name them with\n"
                    "--input (bt check subtrees/x.xml --input target).",
                    1,
                    100,
                    {{"--tree", "ID", "the tree to check (default: main_tree_to_execute, or the only tree)"},
                     {"--input", "KEY",
                      "a blackboard entry the caller fills before the tree runs (a mission's input; a subtree's "
                      "remapped port, to check a subtree file alone; repeatable)",
                      true}}},
        &btCheck}},
      ""};
  return group.run(args);
}

}  // namespace trolleybot::apps
