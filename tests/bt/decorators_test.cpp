// Built-in decorators and actions, including the timing ones on a simulated clock.

#include <gtest/gtest.h>

#include "bt_test_util.h"

namespace trolleybot::bt {
namespace {

using testing::calls;
using testing::Harness;
using testing::inputs;
using S = NodeStatus;

TEST(Decorators, InverterAndForce) {
  EXPECT_EQ(Harness("<Inverter><AlwaysSuccess/></Inverter>").tick(), S::FAILURE);
  EXPECT_EQ(Harness("<Inverter><AlwaysFailure/></Inverter>").tick(), S::SUCCESS);
  EXPECT_EQ(Harness("<ForceSuccess><AlwaysFailure/></ForceSuccess>").tick(), S::SUCCESS);
  EXPECT_EQ(Harness("<ForceFailure><AlwaysSuccess/></ForceFailure>").tick(), S::FAILURE);
  EXPECT_EQ(Harness(R"(<ForceSuccess><AsyncAction duration="2"/></ForceSuccess>)").tick(), S::RUNNING);
}

TEST(Decorators, EveryDecoratorResetsAFinishedChild) {
  // PassThrough resets nothing itself: the engine resets its finished child
  // after each tick (BT.CPP v4's DecoratorNode::executeTick).
  Harness h(R"(<PassThrough><AlwaysSuccess name="leaf"/></PassThrough>)");
  EXPECT_EQ(h.tick(), S::SUCCESS);
  for (const auto& n : h.tree.nodes()) EXPECT_EQ(n->status(), S::IDLE) << n->fullPath();
  // So a stateful child is started again on the next cycle, not left at
  // its old SUCCESS.
  Harness r(R"(<Repeat num_cycles="2"><PassThrough><AsyncAction name="a" duration="1"/></PassThrough></Repeat>)");
  EXPECT_EQ(r.run(), S::SUCCESS);
  EXPECT_EQ(calls().start["a"], 2);
  Harness f(
      R"(<Repeat num_cycles="2"><Inverter><PassThrough><AsyncAction name="a" duration="1" result="FAILURE"/></PassThrough></Inverter></Repeat>)");
  EXPECT_EQ(f.run(), S::SUCCESS);
  EXPECT_EQ(calls().start["a"], 2);
}

TEST(Repeat, RepeatsSuccessesAndStopsAtAFailure) {
  Harness h(R"(<Repeat num_cycles="4"><Script code="n += 1"/></Repeat>)", "", inputs({{"n", Any(0)}}));
  EXPECT_EQ(h.run(), S::SUCCESS);
  EXPECT_EQ(h.bb("n").toInt(), 4);
  Harness f(
      R"(<Repeat num_cycles="4"><Sequence><Script code="n += 1"/><ScriptCondition code="n &lt; 2"/></Sequence></Repeat>)",
      "", inputs({{"n", Any(0)}}));
  EXPECT_EQ(f.run(), S::FAILURE);
  EXPECT_EQ(f.bb("n").toInt(), 2);
}

TEST(RetryUntilSuccessful, RetriesUpToTheAttempts) {
  Harness h(
      R"(<RetryUntilSuccessful num_attempts="5"><Sequence><Script code="n += 1"/><ScriptCondition code="n == 3"/></Sequence></RetryUntilSuccessful>)",
      "", inputs({{"n", Any(0)}}));
  EXPECT_EQ(h.run(), S::SUCCESS);
  EXPECT_EQ(h.bb("n").toInt(), 3);
  // A child failed by its _failureIf is never ticked, but every attempt
  // counts: three attempts, three failures, no tick.
  Harness f(
      R"(<RetryUntilSuccessful num_attempts="3"><Count name="c" _failureIf="true" _onFailure="tries += 1"/></RetryUntilSuccessful>)",
      "", inputs({{"tries", Any(0)}}));
  EXPECT_EQ(f.run(), S::FAILURE);
  EXPECT_EQ(f.bb("tries").toInt(), 3);
  EXPECT_EQ(calls().ticks["c"], 0);
  // Failing until the third attempt succeeds.
  Harness g(
      R"(<RetryUntilSuccessful num_attempts="5"><Sequence><Script code="n += 1"/><Count name="d" _failureIf="n < 3"/></Sequence></RetryUntilSuccessful>)",
      "", inputs({{"n", Any(0)}}));
  EXPECT_EQ(g.run(), S::SUCCESS);
  EXPECT_EQ(g.bb("n").toInt(), 3);
  EXPECT_EQ(calls().ticks["d"], 1);
}

TEST(KeepRunningUntilFailure, TurnsSuccessIntoRunning) {
  Harness h(R"(<KeepRunningUntilFailure><ScriptCondition code="ok"/></KeepRunningUntilFailure>)", "",
            inputs({{"ok", Any(true)}}));
  EXPECT_EQ(h.tick(), S::RUNNING);
  EXPECT_EQ(h.tick(), S::RUNNING);
  h.tree.rootBlackboard()->set("ok", Any(false));
  EXPECT_EQ(h.tick(), S::FAILURE);
}

TEST(Timeout, HaltsASlowChildOnTheSimulatedClock) {
  Harness h(R"(<Timeout msec="55"><AsyncAction name="slow" duration="100"/></Timeout>)");
  int ticks = 0;
  S s = S::RUNNING;
  while (s == S::RUNNING && ticks < 100) {
    s = h.tick(0.01);
    ++ticks;
  }
  EXPECT_EQ(s, S::FAILURE);
  EXPECT_EQ(ticks, 7);  // t = 0, 10, ..., 60 ms: the 55 ms deadline is seen at 60 ms
  EXPECT_EQ(calls().halted["slow"], 1);
  Harness quick(R"(<Timeout msec="50"><AsyncAction name="quick" duration="2"/></Timeout>)");
  EXPECT_EQ(quick.run(), S::SUCCESS);
}

TEST(Delay, TicksTheChildOnlyAfterTheDelay) {
  Harness h(R"(<Delay delay_msec="25"><Count name="c"/></Delay>)");
  EXPECT_EQ(h.tick(0.01), S::RUNNING);
  EXPECT_EQ(h.tick(0.01), S::RUNNING);
  EXPECT_EQ(h.tick(0.01), S::RUNNING);
  EXPECT_EQ(calls().ticks["c"], 0);
  EXPECT_EQ(h.tick(0.01), S::SUCCESS);  // at 30 ms, past the 25 ms delay
  EXPECT_EQ(calls().ticks["c"], 1);
}

TEST(Sleep, SleepsOnTheSimulatedClock) {
  Harness h(R"(<Sleep msec="100"/>)");
  int ticks = 0;
  while (h.tick(0.03) == S::RUNNING) ++ticks;
  EXPECT_EQ(ticks, 4);  // RUNNING at 0, 30, 60, 90 ms; SUCCESS at 120 ms
  EXPECT_EQ(Harness(R"(<Sleep msec="0"/>)").tick(), S::SUCCESS);
}

TEST(RateController, TicksTheChildAtMostAtTheRate) {
  // 8 Hz: the child is ticked at 0 and then whenever 0.125 s have passed
  // since its last success (0.13, 0.26, 0.39 s with 10 ms ticks); the
  // PipelineSequence keeps the decorator from being reset, as in Nav2 trees.
  Harness h(
      R"(<PipelineSequence><RateController hz="8"><Count name="c"/></RateController><AsyncAction duration="100"/></PipelineSequence>)");
  for (int i = 0; i < 50; ++i) h.tick(0.01);  // 0 .. 0.49 s
  EXPECT_EQ(calls().ticks["c"], 4);
}

TEST(RunOnce, RunsOnceThenSkipsOrRepeatsTheResult) {
  Harness h(R"(<Sequence><RunOnce><Count name="c"/></RunOnce><Count name="d"/></Sequence>)");
  EXPECT_EQ(h.tick(), S::SUCCESS);
  EXPECT_EQ(h.tick(), S::SUCCESS);
  EXPECT_EQ(calls().ticks["c"], 1);
  EXPECT_EQ(calls().ticks["d"], 2);
  Harness keep(R"(<RunOnce then_skip="false"><AlwaysFailure/></RunOnce>)");
  EXPECT_EQ(keep.tick(), S::FAILURE);
  EXPECT_EQ(keep.tick(), S::FAILURE);
}

TEST(Precondition, GuardsTheChild) {
  Harness h(R"(<Precondition if="battery > 20" else="SKIPPED"><Count name="c"/></Precondition>)", "",
            inputs({{"battery", Any(10)}}));
  EXPECT_EQ(h.tick(), S::SKIPPED);
  h.tree.rootBlackboard()->set("battery", Any(50));
  EXPECT_EQ(h.tick(), S::SUCCESS);
  EXPECT_EQ(calls().ticks["c"], 1);
  Harness d(R"(<Precondition if="false"><Count/></Precondition>)");
  EXPECT_EQ(d.tick(), S::FAILURE);  // default else
}

TEST(Actions, SetBlackboardCopiesLiteralsAndEntries) {
  Harness h(
      R"(<Sequence><SetBlackboard value="42" output_key="answer"/><SetBlackboard value="{answer}" output_key="copy"/>
      <ScriptCondition code="copy + 1 == 43"/></Sequence>)");
  EXPECT_EQ(h.tick(), S::SUCCESS);
  EXPECT_EQ(h.bb("copy").toString(), "42");
}

}  // namespace
}  // namespace trolleybot::bt
