#include "common/workers.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace trolleybot {

Workers::Workers(int threads, WorkTiming timing) : timing_(timing) {
  for (int i = 0; i < std::max(0, threads); ++i) threads_.emplace_back([this] { loop(); });
}

Workers::~Workers() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
    // What is left stops early: queued jobs run with cancelled meters.
    for (auto& [state, run] : queue_) state->meter.cancel();
    for (JobState* s : running_) s->meter.cancel();
  }
  wake_.notify_all();
  for (std::thread& t : threads_) t.join();
}

namespace {

void runJob(Workers::JobState& s, const std::function<void()>& run) {
  std::exception_ptr error;
  try {
    run();
  } catch (...) {
    error = std::current_exception();
  }
  {
    std::lock_guard<std::mutex> lock(s.mutex);
    s.error = error;
    s.finished = true;
  }
  s.done_cv.notify_all();
}

}  // namespace

void Workers::enqueue(std::shared_ptr<JobState> state, std::function<void()> run) {
  ++submitted_;
  if (threads_.empty()) {
    runJob(*state, run);
    return;
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    queue_.emplace_back(std::move(state), std::move(run));
  }
  wake_.notify_one();
}

void Workers::loop() {
  for (;;) {
    std::pair<std::shared_ptr<JobState>, std::function<void()>> job;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      wake_.wait(lock, [this] { return stop_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stopping, nothing left
      job = std::move(queue_.front());
      queue_.pop_front();
      running_.push_back(job.first.get());
    }
    runJob(*job.first, job.second);
    std::lock_guard<std::mutex> lock(mutex_);
    running_.erase(std::find(running_.begin(), running_.end(), job.first.get()));
  }
}

void Workers::waitFinished(JobState& s) {
  std::unique_lock<std::mutex> lock(s.mutex);
  s.done_cv.wait(lock, [&] { return s.finished; });
}

bool Workers::due(JobState& s) {
  if (timing_ == WorkTiming::kWallClock) {
    std::lock_guard<std::mutex> lock(s.mutex);
    return s.finished;
  }
  const long elapsed = period_ - s.asked;
  if (elapsed < 1) return false;  // never in the period it was asked in
  // Behind the reference machine: wait until the job has finished or has
  // done more than the periods since it was asked buy (then it is not due yet).
  const double budget = static_cast<double>(elapsed) * s.per_period;
  bool finished;
  {
    std::unique_lock<std::mutex> lock(s.mutex);
    if (!s.finished && static_cast<double>(s.meter.done()) <= budget) {
      const auto t0 = std::chrono::steady_clock::now();
      while (!s.finished && static_cast<double>(s.meter.done()) <= budget)
        s.done_cv.wait_for(lock, std::chrono::microseconds(200));
      waited_ms_ += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    }
    finished = s.finished;
  }
  if (!finished) return false;
  const double work = static_cast<double>(s.meter.done());
  const long periods = std::max(1L, static_cast<long>(std::ceil(work / s.per_period - 1e-9)));
  return elapsed >= periods;
}

}  // namespace trolleybot
