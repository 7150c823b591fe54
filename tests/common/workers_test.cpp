// The worker model (common/workers.h): when a result is due never depends
// on the threads or how long a job took.

#include "common/workers.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>

namespace trolleybot {
namespace {

/// The first period at which a job of `work` units (W = `per_period`),
/// asked at period `asked`, is due, with `threads` workers; `sleep_ms`
/// makes the job slow on the wall clock (its work stays the same).
long dueAt(int threads, long asked, int64_t work, double per_period, int sleep_ms = 0) {
  Workers w(threads, WorkTiming::kSimulated);
  w.setPeriod(asked);
  Workers::Ticket<int64_t> t = w.submit<int64_t>(per_period, [=](WorkMeter& m) {
    for (int64_t i = 0; i < work; ++i) {
      m.add(1);
      if (sleep_ms > 0 && i % 50 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(sleep_ms));
    }
    return work;
  });
  for (long k = asked;; ++k) {
    w.setPeriod(k);
    if (t.due()) {
      EXPECT_EQ(t.take(), work);
      return k;
    }
    if (k > asked + 1000) return -1;
  }
}

TEST(Workers, AResultIsDueAtTheAskedPeriodPlusItsWorkOverW) {
  for (int threads : {0, 1, 2}) {
    EXPECT_EQ(dueAt(threads, 10, 250, 100.0), 13) << threads;  // ⌈250 / 100⌉ = 3
    EXPECT_EQ(dueAt(threads, 10, 300, 100.0), 13) << threads;  // exactly 3 periods' worth
    EXPECT_EQ(dueAt(threads, 10, 301, 100.0), 14) << threads;
    // Never in the period it was asked in, however little it is.
    EXPECT_EQ(dueAt(threads, 5, 0, 100.0), 6) << threads;
    EXPECT_EQ(dueAt(threads, 5, 1, 100.0), 6) << threads;
  }
}

TEST(Workers, ASlowWorkerIsWaitedForNotLetThrough) {
  // A job slow on the wall clock (sleeps) but small in work: due at the same
  // period as on a fast one; the loop waits for it (waitedMs), so a
  // simulated mission does not depend on the machine.
  EXPECT_EQ(dueAt(1, 0, 120, 100.0, 5), 2);
  Workers w(1, WorkTiming::kSimulated);
  Workers::Ticket<int> t = w.submit<int>(1000.0, [](WorkMeter& m) {
    std::this_thread::sleep_for(std::chrono::milliseconds(30));
    m.add(10);
    return 7;
  });
  w.setPeriod(1);
  ASSERT_TRUE(t.due());
  EXPECT_EQ(t.take(), 7);
  EXPECT_GT(w.waitedMs(), 0.0);
}

TEST(Workers, OnTheWallClockAResultIsDueWhenItIsThere) {
  Workers w(1, WorkTiming::kWallClock);
  std::atomic<bool> go{false};
  Workers::Ticket<int> t = w.submit<int>(1.0, [&](WorkMeter& m) {
    while (!go) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    m.add(1000000);  // far more than any period buys: it does not matter here
    return 3;
  });
  for (long k = 0; k < 5; ++k) {
    w.setPeriod(k);
    EXPECT_FALSE(t.due()) << "the job has not run yet";  // never waits for it
  }
  go = true;
  while (!t.due()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  EXPECT_EQ(t.take(), 3);
  EXPECT_EQ(w.waitedMs(), 0.0);
}

TEST(Workers, CancellingStopsAJobThatChecksItsMeter) {
  Workers w(1, WorkTiming::kSimulated);
  std::atomic<bool> started{false}, stopped{false};
  Workers::Ticket<int> t = w.submit<int>(1.0, [&](WorkMeter& m) {
    started = true;
    while (!m.cancelled()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    stopped = true;
    return 0;
  });
  while (!started) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  t.cancelAndWait();
  EXPECT_TRUE(stopped);
  EXPECT_FALSE(t.valid());
}

TEST(Workers, WhatAJobThrowsComesOutOfTake) {
  for (int threads : {0, 1}) {
    Workers w(threads, WorkTiming::kSimulated);
    Workers::Ticket<int> t = w.submit<int>(1.0, [](WorkMeter&) -> int { throw std::runtime_error("no map"); });
    w.setPeriod(1);
    ASSERT_TRUE(t.due());
    EXPECT_THROW(t.take(), std::runtime_error);
  }
}

TEST(Workers, JobsLeftStopWithTheWorkers) {
  // Destroying the workers with a job running and jobs queued cancels their
  // meters (they return early), so nothing is left hanging: not the
  // destructor, not a ticket that waits for its job afterwards.
  Workers::Ticket<int> last;
  std::atomic<int> returned{0};
  std::vector<Workers::Ticket<int>> keep;  // outlive the workers: nothing cancels them but the workers
  {
    Workers w(1, WorkTiming::kSimulated);
    for (int i = 0; i < 5; ++i)
      keep.push_back(w.submit<int>(1.0, [&](WorkMeter& m) {
        while (!m.cancelled()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
        ++returned;
        return 1;
      }));
    last = std::move(keep.back());
    keep.pop_back();
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  EXPECT_EQ(returned.load(), 5);
  last.cancelAndWait();
}

}  // namespace
}  // namespace trolleybot
