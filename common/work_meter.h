#pragma once
/// The work a job has done so far, in its own deterministic unit (search
/// expansions, cells settled, scans), published as it goes, and its
/// cancellation. A job adds every unit it does; the loop reads the count to
/// decide, without a clock, whether the job can be due yet (common/workers.h).

#include <atomic>
#include <cstdint>

namespace trolleybot {

class WorkMeter {
 public:
  void add(int64_t n) { done_.fetch_add(n, std::memory_order_release); }
  int64_t done() const { return done_.load(std::memory_order_acquire); }
  /// Asks the job to stop early (it checks now and then; its result is discarded).
  void cancel() { cancelled_.store(true, std::memory_order_release); }
  bool cancelled() const { return cancelled_.load(std::memory_order_acquire); }

 private:
  std::atomic<int64_t> done_{0};
  std::atomic<bool> cancelled_{false};
};

}  // namespace trolleybot
