#pragma once
/// One worker model for everything the control loop must not wait for
/// (planning, target selection, a scan's preparation): jobs run on a few
/// threads, and when a result may be used is decided without a clock.
///
/// A job asked in control period k whose work came to `work` units (its own
/// deterministic count: expansions, cells, scans) is due at period
/// k + max(1, ⌈work / W⌉), W being how many units one period buys on the
/// reference machine (skills.workers.*_per_period). Under simulated timing the
/// loop, asking at period p whether a job is due, waits for a worker that is
/// behind — until the job has finished or its meter has passed (p − k)·W —
/// and the wait is counted (waitedMs), not a stall: the simulated robot does
/// not move meanwhile. So a simulated mission is the same bit for bit with 0,
/// 1 or 2 threads, and its simulated time includes what thinking costs. Under
/// wall-clock timing (a robot) a result is due as soon as it is there.
///
/// With 0 threads every job runs on the caller's thread when submitted
/// (the same results, for tests and single-threaded tools).

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>
#include <vector>

#include "common/work_meter.h"

namespace trolleybot {

enum class WorkTiming { kSimulated, kWallClock };

class Workers {
 public:
  /// What a job shares with its ticket.
  struct JobState {
    WorkMeter meter;
    long asked = 0;           ///< the period it was submitted in
    double per_period = 1.0;  ///< W: units of its work one period buys
    std::mutex mutex;
    std::condition_variable done_cv;
    bool finished = false;
    std::exception_ptr error;
  };

  /// A job's result, once it is due. Move-only; dropping it cancels the job.
  template <typename R>
  class Ticket {
   public:
    Ticket() = default;
    Ticket(Ticket&&) noexcept = default;
    Ticket& operator=(Ticket&& o) noexcept {
      if (this != &o) {
        cancel();
        workers_ = o.workers_;
        state_ = std::move(o.state_);
        result_ = std::move(o.result_);
      }
      return *this;
    }
    ~Ticket() { cancel(); }
    bool valid() const { return state_ != nullptr; }
    /// Due now (see the class comment); may wait for a late worker under
    /// simulated timing. False for an invalid ticket.
    bool due() { return state_ && workers_->due(*state_); }
    /// The result (call once, when due()); rethrows what the job threw.
    R take() {
      std::shared_ptr<JobState> s = std::move(state_);
      if (s->error) std::rethrow_exception(s->error);
      return std::move(**result_);
    }
    /// Waits until the job has finished (the wait counted as waitedMs) and
    /// takes its result: for a result whose use is fixed by the caller's own
    /// deterministic rule (the mapper's layout, applied layout_lag scans on).
    R waitAndTake() {
      bool finished;
      {
        std::lock_guard<std::mutex> lock(state_->mutex);
        finished = state_->finished;
      }
      if (!finished) {
        const auto t0 = std::chrono::steady_clock::now();
        Workers::waitFinished(*state_);
        workers_->waited_ms_ +=
            std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      }
      return take();
    }
    /// The period it was asked in.
    long asked() const { return state_ ? state_->asked : -1; }
    /// The work done so far.
    int64_t work() const { return state_ ? state_->meter.done() : 0; }
    /// Cancels the job (its result is discarded); returns at once.
    void cancel() {
      if (state_) state_->meter.cancel();
      state_.reset();
    }
    /// Cancels the job and waits until it has stopped (it used something the
    /// caller is about to use again).
    void cancelAndWait() {
      if (!state_) return;
      state_->meter.cancel();
      Workers::waitFinished(*state_);
      state_.reset();
    }

   private:
    friend class Workers;
    Workers* workers_ = nullptr;
    std::shared_ptr<JobState> state_;
    std::shared_ptr<std::optional<R>> result_;
  };

  /// `threads` >= 0 (0: jobs run when submitted, on the caller's thread).
  Workers(int threads, WorkTiming timing);
  ~Workers();
  Workers(const Workers&) = delete;
  Workers& operator=(const Workers&) = delete;

  /// The control period now: jobs submitted from now on are asked at k.
  void setPeriod(long k) { period_ = k; }
  long period() const { return period_; }
  WorkTiming timing() const { return timing_; }
  int threads() const { return static_cast<int>(threads_.size()); }

  /// Submits `fn`, which adds its work to the meter it is given (and may stop
  /// early when the meter is cancelled); W = `per_period` (> 0) units a period.
  template <typename R>
  Ticket<R> submit(double per_period, std::function<R(WorkMeter&)> fn) {
    Ticket<R> t;
    t.workers_ = this;
    t.state_ = std::make_shared<JobState>();
    t.state_->asked = period_;
    t.state_->per_period = per_period > 0.0 ? per_period : 1.0;
    t.result_ = std::make_shared<std::optional<R>>();
    enqueue(t.state_, [state = t.state_.get(), result = t.result_, fn = std::move(fn)] { *result = fn(state->meter); });
    return t;
  }

  /// [ms] the loop has waited for late workers (simulated timing), in all.
  double waitedMs() const { return waited_ms_; }
  /// Jobs submitted, and those whose result was due later than one period.
  int64_t submitted() const { return submitted_; }

 private:
  void enqueue(std::shared_ptr<JobState> state, std::function<void()> run);
  bool due(JobState& s);
  static void waitFinished(JobState& s);
  void loop();

  WorkTiming timing_;
  long period_ = 0;
  double waited_ms_ = 0.0;
  int64_t submitted_ = 0;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stop_ = false;
  std::deque<std::pair<std::shared_ptr<JobState>, std::function<void()>>> queue_;
  std::vector<JobState*> running_;  ///< the jobs on a thread now
  std::vector<std::thread> threads_;
};

}  // namespace trolleybot
