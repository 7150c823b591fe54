#pragma once
/// Injected time: every component reads a Clock, so that the simulator can run
/// missions on a deterministic simulated clock and ROS on ros::Time.

#include <chrono>

namespace trolleybot {

/// A source of time in seconds since an arbitrary epoch of the clock.
class Clock {
 public:
  virtual ~Clock() = default;
  virtual double now() const = 0;
};

/// Simulated time, advanced explicitly by its owner (the simulator or a test).
class SimClock : public Clock {
 public:
  explicit SimClock(double start = 0.0) : t_(start) {}
  double now() const override { return t_; }
  void advance(double dt) { t_ += dt; }
  void set(double t) { t_ = t; }

 private:
  double t_;
};

/// Wall-clock time from std::chrono::steady_clock.
class SteadyClock : public Clock {
 public:
  double now() const override {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
  }
};

}  // namespace trolleybot
