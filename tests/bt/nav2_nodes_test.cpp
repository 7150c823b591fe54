// Nav2's RateController, PipelineSequence, RecoveryNode and RoundRobin
// against Nav2's documented semantics (docs.nav2.org, "Configuring BT XML"),
// and the decorator rule of BehaviorTree.CPP v4 they rely on: a child that
// finished is reset, so the next tick starts it afresh.

#include <gtest/gtest.h>

#include "bt_test_util.h"

namespace trolleybot::bt {
namespace {

using testing::calls;
using testing::Harness;
using testing::inputs;
using S = NodeStatus;

// Ticks of 1/64 s and rates of 8 Hz are exact in binary: no rounding
// decides whether a period has passed.
constexpr double kDt = 1.0 / 64.0;

TEST(RateController, AStatefulChildSleepsOnEveryCycle) {
  // The minimal form of the bug: the second and third Sleep returned the
  // first one's SUCCESS at once, so the three cycles took 0.1 s, not 0.3 s.
  auto bb = Blackboard::create();
  bb->set("n", Any(0));
  Harness h(R"(<Repeat num_cycles="3"><Sequence>
      <RateController hz="100"><Sleep name="nap" msec="100"/></RateController>
      <Script code="n := n + 1"/></Sequence></Repeat>)",
            "", bb);
  int naps = 0;
  h.tree.subscribe([&](double, const TreeNode& node, S prev, S next) {
    if (node.name() == "nap" && prev == S::IDLE && next == S::RUNNING) ++naps;
  });
  EXPECT_EQ(h.run(1000, kDt), S::SUCCESS);
  EXPECT_EQ(naps, 3);
  EXPECT_EQ(h.bb("n").toInt(), 3);
  // Three sleeps of 0.1 s on the tree's clock, each seen within one tick.
  EXPECT_GE(h.clock.now(), 0.3);
  EXPECT_LE(h.clock.now(), 0.3 + 3 * kDt + 1e-9);
}

TEST(RateController, RunsAStatefulChildAgainWhenReentered) {
  // Reset by its parent (Repeat), the RateController starts its child anew.
  Harness h(
      R"(<Repeat num_cycles="2"><RateController hz="8"><AsyncAction name="a" duration="1"/></RateController></Repeat>)");
  EXPECT_EQ(h.run(100, kDt), S::SUCCESS);
  EXPECT_EQ(calls().start["a"], 2);
  // Kept running by a PipelineSequence, it starts its child again a period
  // after each success: at 0, 9/64, 18/64 and 27/64 s (each run takes 1/64 s).
  Harness p(R"(<PipelineSequence>
      <RateController hz="8"><AsyncAction name="a" duration="1"/></RateController>
      <AsyncAction name="long" duration="1000"/></PipelineSequence>)");
  for (int i = 0; i < 30; ++i) p.tick(kDt);  // 0 .. 29/64 s
  EXPECT_EQ(calls().start["a"], 4);
}

TEST(RateController, TicksTheChildAtMostAtTheRateAndRunningInBetween) {
  Harness h(R"(<PipelineSequence>
      <RateController name="rc" hz="8"><Count name="c"/></RateController>
      <AsyncAction name="long" duration="1000"/></PipelineSequence>)");
  const TreeNode* rc = nullptr;
  for (const auto& n : h.tree.nodes())
    if (n->name() == "rc") rc = n.get();
  ASSERT_NE(rc, nullptr);
  for (int i = 0; i < 64; ++i) {  // 0 .. 63/64 s: ticked at 0, 1/8, ..., 7/8 s
    h.tick(kDt);
    if (i % 8 != 0) {
      EXPECT_EQ(rc->status(), S::RUNNING) << "between periods, at tick " << i;
    }
  }
  EXPECT_EQ(calls().ticks["c"], 8);
}

TEST(RateController, KeepsTickingARunningChild) {
  Harness h(R"(<RateController hz="1"><AsyncAction name="a" duration="3"/></RateController>)");
  EXPECT_EQ(h.tick(kDt), S::RUNNING);
  EXPECT_EQ(h.tick(kDt), S::RUNNING);
  EXPECT_EQ(h.tick(kDt), S::RUNNING);
  EXPECT_EQ(h.tick(kDt), S::SUCCESS);  // within 4/64 s of a 1 s period
  EXPECT_EQ(calls().running["a"], 3);
}

TEST(RateController, PassesOnAFailure) {
  EXPECT_EQ(Harness(R"(<RateController hz="8"><AlwaysFailure/></RateController>)").tick(), S::FAILURE);
}

TEST(PipelineSequence, TicksAllEarlierChildrenUpToTheRunningOne) {
  Harness h(R"(<PipelineSequence>
      <Replay name="a" statuses="RUNNING,SUCCESS"/>
      <Replay name="b" statuses="RUNNING,RUNNING,SUCCESS"/></PipelineSequence>)");
  EXPECT_EQ(h.tick(), S::RUNNING);  // a runs: b is not reached
  EXPECT_EQ(calls().ticks["b"], 0);
  EXPECT_EQ(h.tick(), S::RUNNING);  // a succeeded, b runs
  EXPECT_EQ(h.tick(), S::RUNNING);  // a is ticked again while b runs
  EXPECT_EQ(calls().ticks["a"], 3);
  EXPECT_EQ(h.tick(), S::SUCCESS);
  EXPECT_EQ(calls().ticks["b"], 3);
}

TEST(PipelineSequence, AnEarlierChildRunningAgainDoesNotStopTheLaterOne) {
  Harness h(R"(<PipelineSequence>
      <Replay name="a" statuses="SUCCESS,RUNNING,SUCCESS"/>
      <Replay name="b" statuses="RUNNING,RUNNING,SUCCESS"/></PipelineSequence>)");
  EXPECT_EQ(h.tick(), S::RUNNING);
  EXPECT_EQ(h.tick(), S::RUNNING);  // a RUNNING, b still ticked
  EXPECT_EQ(calls().ticks["b"], 2);
  EXPECT_EQ(h.tick(), S::SUCCESS);
}

TEST(PipelineSequence, AFailureHaltsAllAndRestartsFromTheFirst) {
  // a later child failing halts the earlier running one
  Harness h(R"(<PipelineSequence>
      <Replay name="a" statuses="SUCCESS,RUNNING"/>
      <Replay name="b" statuses="RUNNING,FAILURE"/></PipelineSequence>)");
  EXPECT_EQ(h.tick(), S::RUNNING);
  EXPECT_EQ(h.tick(), S::FAILURE);
  EXPECT_EQ(calls().halted["a"], 1);
  EXPECT_EQ(h.tick(), S::RUNNING);  // from the first child again: a runs, b waits
  EXPECT_EQ(calls().ticks["b"], 2);
  // an earlier child failing halts the later running one
  Harness g(R"(<PipelineSequence>
      <Replay name="a" statuses="SUCCESS,FAILURE"/>
      <AsyncAction name="b" duration="5"/></PipelineSequence>)");
  EXPECT_EQ(g.tick(), S::RUNNING);
  EXPECT_EQ(g.tick(), S::FAILURE);
  EXPECT_EQ(calls().halted["b"], 1);
  for (const auto& n : g.tree.nodes()) EXPECT_EQ(n->status(), S::IDLE) << n->fullPath();
}

TEST(RecoveryNode, SucceedsWithTheFirstChildWithoutRecovering) {
  Harness h(R"(<RecoveryNode><Count name="action"/><Count name="recovery"/></RecoveryNode>)");
  EXPECT_EQ(h.tick(), S::SUCCESS);
  EXPECT_EQ(calls().ticks["recovery"], 0);
}

TEST(RecoveryNode, RetriesTheFirstChildAfterEachSuccessfulRecovery) {
  // Fails for good after number_of_retries recoveries: 1 + 3 attempts.
  Harness h(R"(<RecoveryNode number_of_retries="3">
      <Replay name="action" statuses="FAILURE"/><Count name="recovery"/></RecoveryNode>)");
  EXPECT_EQ(h.tick(), S::FAILURE);
  EXPECT_EQ(calls().ticks["action"], 4);
  EXPECT_EQ(calls().ticks["recovery"], 3);
  // The default is one retry.
  Harness d(R"(<RecoveryNode><Replay name="action" statuses="FAILURE"/><Count name="recovery"/></RecoveryNode>)");
  EXPECT_EQ(d.tick(), S::FAILURE);
  EXPECT_EQ(calls().ticks["action"], 2);
  // Succeeds when a retry does; the next run counts its retries afresh.
  Harness s(R"(<RecoveryNode number_of_retries="1">
      <Replay name="action" statuses="FAILURE,SUCCESS,FAILURE,SUCCESS"/><Count name="recovery"/></RecoveryNode>)");
  EXPECT_EQ(s.tick(), S::SUCCESS);
  EXPECT_EQ(s.tick(), S::SUCCESS);
  EXPECT_EQ(calls().ticks["recovery"], 2);
}

TEST(RecoveryNode, FailsWhenTheRecoveryFails) {
  Harness h(R"(<RecoveryNode number_of_retries="5">
      <Replay name="action" statuses="FAILURE"/><Replay name="recovery" statuses="FAILURE"/></RecoveryNode>)");
  EXPECT_EQ(h.tick(), S::FAILURE);
  EXPECT_EQ(calls().ticks["action"], 1);
  EXPECT_EQ(calls().ticks["recovery"], 1);
}

TEST(RecoveryNode, ARunningRecoveryIsResumedNotTheFirstChild) {
  Harness h(R"(<RecoveryNode>
      <Replay name="action" statuses="FAILURE,SUCCESS"/><AsyncAction name="recovery" duration="2"/></RecoveryNode>)");
  EXPECT_EQ(h.tick(), S::RUNNING);
  EXPECT_EQ(h.tick(), S::RUNNING);
  EXPECT_EQ(calls().ticks["action"], 1);
  EXPECT_EQ(h.tick(), S::SUCCESS);  // the recovery succeeded: the action is retried
  EXPECT_EQ(calls().ticks["action"], 2);
}

TEST(RoundRobin, TicksTheChildrenInTurnOnePerSuccess) {
  Harness h(R"(<RoundRobin><Count name="a"/><Count name="b"/><Count name="c"/></RoundRobin>)");
  for (int i = 0; i < 4; ++i) EXPECT_EQ(h.tick(), S::SUCCESS);
  EXPECT_EQ(calls().ticks["a"], 2);  // a, b, c, a
  EXPECT_EQ(calls().ticks["b"], 1);
  EXPECT_EQ(calls().ticks["c"], 1);
}

TEST(RoundRobin, SucceedsAtTheFirstSuccessAndResumesAfterIt) {
  Harness h(R"(<RoundRobin><Replay name="a" statuses="FAILURE"/><Count name="b"/><Count name="c"/></RoundRobin>)");
  EXPECT_EQ(h.tick(), S::SUCCESS);
  EXPECT_EQ(calls().ticks["a"], 1);
  EXPECT_EQ(calls().ticks["b"], 1);
  EXPECT_EQ(calls().ticks["c"], 0);
  EXPECT_EQ(h.tick(), S::SUCCESS);  // resumes at the next child, c
  EXPECT_EQ(calls().ticks["c"], 1);
  EXPECT_EQ(calls().ticks["a"], 1);
}

TEST(RoundRobin, ARunningChildIsTickedAgainNext) {
  Harness h(R"(<RoundRobin><AsyncAction name="a" duration="1"/><Count name="b"/></RoundRobin>)");
  EXPECT_EQ(h.tick(), S::RUNNING);
  EXPECT_EQ(h.tick(), S::SUCCESS);
  EXPECT_EQ(calls().ticks["b"], 0);
  EXPECT_EQ(h.tick(), S::SUCCESS);
  EXPECT_EQ(calls().ticks["b"], 1);
}

TEST(RoundRobin, FailsWhenEveryChildFailed) {
  Harness h(R"(<RoundRobin><Replay name="a" statuses="FAILURE"/><Replay name="b" statuses="FAILURE"/></RoundRobin>)");
  EXPECT_EQ(h.tick(), S::FAILURE);
  EXPECT_EQ(calls().ticks["a"], 1);
  EXPECT_EQ(calls().ticks["b"], 1);
  EXPECT_EQ(h.tick(), S::FAILURE);  // each tried once more, from the first
  EXPECT_EQ(calls().ticks["a"], 2);
  EXPECT_EQ(calls().ticks["b"], 2);
}

}  // namespace
}  // namespace trolleybot::bt
