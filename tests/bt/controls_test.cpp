// Semantics of the built-in control nodes, as in BehaviorTree.CPP v4 and Nav2.

#include <gtest/gtest.h>

#include "bt_test_util.h"

namespace trolleybot::bt {
namespace {

using testing::calls;
using testing::Harness;
using testing::inputs;
using S = NodeStatus;

TEST(Sequence, RunsChildrenInOrderAndRestartsAfterFailure) {
  Harness h(R"(<Sequence><Count name="a"/><AsyncAction name="b" duration="1"/><Count name="c"/></Sequence>)");
  EXPECT_EQ(h.tick(), S::RUNNING);
  EXPECT_EQ(calls().ticks["a"], 1);
  EXPECT_EQ(h.tick(), S::SUCCESS);
  EXPECT_EQ(calls().ticks["a"], 1);  // not re-ticked while b ran
  EXPECT_EQ(calls().ticks["c"], 1);
  Harness f(R"(<Sequence><Count name="a"/><AlwaysFailure/><Count name="c"/></Sequence>)");
  EXPECT_EQ(f.tick(), S::FAILURE);
  EXPECT_EQ(f.tick(), S::FAILURE);
  EXPECT_EQ(calls().ticks["a"], 2);  // restarts from the first child
  EXPECT_EQ(calls().ticks["c"], 0);
}

TEST(Sequence, AllChildrenSkippedIsSkipped) {
  Harness h(R"(<Sequence><Count name="a" _skipIf="true"/><Count name="b" _skipIf="true"/></Sequence>)");
  EXPECT_EQ(h.tick(), S::SKIPPED);
  EXPECT_EQ(calls().ticks["a"], 0);
  Harness g(R"(<Sequence><Count name="a" _skipIf="true"/><Count name="b"/></Sequence>)");
  EXPECT_EQ(g.tick(), S::SUCCESS);
}

TEST(SequenceWithMemory, ResumesAtTheFailedChild) {
  Harness h(
      R"(<SequenceWithMemory><Count name="a"/><ScriptCondition code="ok"/><Count name="c"/></SequenceWithMemory>)", "",
      inputs({{"ok", Any(false)}}));
  EXPECT_NE(h.run(), S::SUCCESS);
  h.tree.rootBlackboard()->set("ok", Any(true));
  EXPECT_EQ(h.run(), S::SUCCESS);
  EXPECT_EQ(calls().ticks["a"], 1);  // memory: a was not ticked again
  EXPECT_EQ(calls().ticks["c"], 1);
}

TEST(ReactiveSequence, HaltsTheRunningChildWhenAConditionFails) {
  Harness h(
      R"(<ReactiveSequence><ScriptCondition code="go"/><AsyncAction name="move" duration="5"/></ReactiveSequence>)", "",
      inputs({{"go", Any(true)}}));
  EXPECT_EQ(h.tick(), S::RUNNING);
  EXPECT_EQ(h.tick(), S::RUNNING);
  h.tree.rootBlackboard()->set("go", Any(false));
  EXPECT_EQ(h.tick(), S::FAILURE);
  EXPECT_EQ(calls().halted["move"], 1);
  for (const auto& n : h.tree.nodes()) EXPECT_EQ(n->status(), S::IDLE) << n->fullPath();
}

TEST(ReactiveSequence, AnEarlierRunningChildHaltsALaterOne) {
  Harness h(
      R"(<ReactiveSequence><AsyncAction name="first" duration="0"/><AsyncAction name="second" duration="5"/></ReactiveSequence>)",
      "");
  EXPECT_EQ(h.tick(), S::RUNNING);  // first succeeds at once, second runs
  EXPECT_EQ(calls().start["second"], 1);
}

TEST(ReactiveFallback, HaltsTheRunningChildWhenAConditionSucceeds) {
  Harness h(
      R"(<ReactiveFallback><ScriptCondition code="done"/><AsyncAction name="work" duration="5"/></ReactiveFallback>)",
      "", inputs({{"done", Any(false)}}));
  EXPECT_EQ(h.tick(), S::RUNNING);
  h.tree.rootBlackboard()->set("done", Any(true));
  EXPECT_EQ(h.tick(), S::SUCCESS);
  EXPECT_EQ(calls().halted["work"], 1);
}

TEST(Fallback, TriesChildrenUntilOneSucceeds) {
  Harness h(R"(<Fallback><AlwaysFailure/><Count name="b"/><Count name="c"/></Fallback>)");
  EXPECT_EQ(h.tick(), S::SUCCESS);
  EXPECT_EQ(calls().ticks["b"], 1);
  EXPECT_EQ(calls().ticks["c"], 0);
  Harness all(R"(<Fallback><AlwaysFailure/><AlwaysFailure/></Fallback>)");
  EXPECT_EQ(all.tick(), S::FAILURE);
}

TEST(Parallel, SuccessAndFailureThresholds) {
  // Two of three must succeed; the slow one is halted when the quick ones do.
  Harness h(R"(<Parallel success_count="2" failure_count="2">
      <AsyncAction name="a" duration="1"/><AsyncAction name="b" duration="2"/><AsyncAction name="slow" duration="9"/></Parallel>)");
  EXPECT_EQ(h.tick(), S::RUNNING);
  EXPECT_EQ(h.tick(), S::RUNNING);
  EXPECT_EQ(h.tick(), S::SUCCESS);
  EXPECT_EQ(calls().halted["slow"], 1);
  // Default: all must succeed, one failure fails.
  Harness f(
      R"(<Parallel><AsyncAction name="a" duration="3"/><AsyncAction name="b" duration="1" result="FAILURE"/></Parallel>)");
  EXPECT_EQ(f.tick(), S::RUNNING);
  EXPECT_EQ(f.tick(), S::FAILURE);
  EXPECT_EQ(calls().halted["a"], 1);
  // Success becomes impossible: 2 needed, 2 of 3 failed.
  Harness g(
      R"(<Parallel success_count="2" failure_count="3"><AlwaysFailure/><AlwaysFailure/><AsyncAction name="x" duration="5"/></Parallel>)");
  EXPECT_EQ(g.tick(), S::FAILURE);
}

TEST(ParallelAll, WaitsForAllAndCountsFailures) {
  Harness h(
      R"(<ParallelAll max_failures="2"><AsyncAction name="a" duration="1" result="FAILURE"/><AsyncAction name="b" duration="3"/></ParallelAll>)");
  EXPECT_EQ(h.tick(), S::RUNNING);
  EXPECT_EQ(h.tick(), S::RUNNING);  // a failed, b still running: keep going
  EXPECT_EQ(h.run(), S::SUCCESS);   // one failure < max_failures
  Harness f(R"(<ParallelAll max_failures="1"><AlwaysFailure/><AsyncAction name="b" duration="2"/></ParallelAll>)");
  EXPECT_EQ(f.run(), S::FAILURE);
  EXPECT_EQ(calls().start["b"], 1);  // b ran to the end before the verdict
}

TEST(IfThenElse, BranchesOnTheCondition) {
  Harness h(
      R"(<IfThenElse><ScriptCondition code="x > 1"/><Script code="r := 'then'"/><Script code="r := 'else'"/></IfThenElse>)",
      "", inputs({{"x", Any(2)}}));
  EXPECT_EQ(h.tick(), S::SUCCESS);
  EXPECT_EQ(h.bb("r").toString(), "then");
  h.tree.rootBlackboard()->set("x", Any(0));
  EXPECT_EQ(h.tick(), S::SUCCESS);
  EXPECT_EQ(h.bb("r").toString(), "else");
  Harness two(R"(<IfThenElse><AlwaysFailure/><AlwaysSuccess/></IfThenElse>)");
  EXPECT_EQ(two.tick(), S::FAILURE);
}

TEST(WhileDoElse, ReevaluatesTheConditionAndHaltsTheOtherBranch) {
  Harness h(
      R"(<WhileDoElse><ScriptCondition code="c"/><AsyncAction name="do" duration="9"/><AsyncAction name="else" duration="9"/></WhileDoElse>)",
      "", inputs({{"c", Any(true)}}));
  EXPECT_EQ(h.tick(), S::RUNNING);
  h.tree.rootBlackboard()->set("c", Any(false));
  EXPECT_EQ(h.tick(), S::RUNNING);
  EXPECT_EQ(calls().halted["do"], 1);
  EXPECT_EQ(calls().start["else"], 1);
}

TEST(Switch, MatchesStringsNumbersAndEnums) {
  const std::string body = R"(<Switch3 variable="{v}" case_1="a" case_2="2" case_3="BLUE">
      <Script code="r := 1"/><Script code="r := 2"/><Script code="r := 3"/><Script code="r := 0"/></Switch3>)";
  for (const auto& [value, expected] : std::vector<std::pair<Any, int>>{
           {Any("a"), 1}, {Any(2), 2}, {Any("2.0"), 2}, {Any(3), 3}, {Any("BLUE"), 3}, {Any("zzz"), 0}}) {
    auto bb = Blackboard::create();
    bb->set("v", value);  // the tree's input
    Harness h(body, "", bb);
    EXPECT_EQ(h.tick(), S::SUCCESS);
    EXPECT_EQ(h.bb("r").toInt(), expected) << value.toString();
  }
}

TEST(RecoveryNode, RetriesAfterASuccessfulRecovery) {
  // The action fails until the recovery has run twice.
  Harness h(R"(<RecoveryNode number_of_retries="3">
      <ScriptCondition code="fixed >= 2"/><Script code="fixed += 1"/></RecoveryNode>)",
            "", inputs({{"fixed", Any(0)}}));
  EXPECT_EQ(h.run(), S::SUCCESS);
  EXPECT_EQ(h.bb("fixed").toInt(), 2);
  Harness g(R"(<RecoveryNode number_of_retries="1"><AlwaysFailure/><Script code="n := 1"/></RecoveryNode>)");
  EXPECT_EQ(g.run(), S::FAILURE);
  Harness r(R"(<RecoveryNode><AlwaysFailure/><AlwaysFailure/></RecoveryNode>)");
  EXPECT_EQ(r.run(), S::FAILURE);
}

TEST(PipelineSequence, ReticksEarlierChildrenWhileALaterOneRuns) {
  Harness h(R"(<PipelineSequence><Count name="plan"/><AsyncAction name="follow" duration="3"/></PipelineSequence>)");
  EXPECT_EQ(h.tick(), S::RUNNING);
  EXPECT_EQ(h.tick(), S::RUNNING);
  EXPECT_EQ(calls().ticks["plan"], 2);
  EXPECT_EQ(h.run(), S::SUCCESS);
  EXPECT_EQ(calls().start["follow"], 1);
}

TEST(RoundRobin, TicksChildrenInTurn) {
  Harness h(R"(<RoundRobin><ScriptCondition code="false"/><Count name="b"/><Count name="c"/></RoundRobin>)");
  EXPECT_EQ(h.tick(), S::SUCCESS);
  EXPECT_EQ(calls().ticks["b"], 1);
  EXPECT_EQ(h.tick(), S::SUCCESS);  // resumes after b: c
  EXPECT_EQ(calls().ticks["c"], 1);
  Harness f(R"(<RoundRobin><AlwaysFailure/><AlwaysFailure/></RoundRobin>)");
  EXPECT_EQ(f.tick(), S::FAILURE);
}

}  // namespace
}  // namespace trolleybot::bt
