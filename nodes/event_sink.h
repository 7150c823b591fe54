#pragma once
/// Where a mission's words go: its events (also kept for the summary),
/// progress lines and debugging traces. Library code prints nothing itself;
/// the command line injects a sink (the terminal, a --trace FILE). The
/// default sink drops everything.

#include <string>

namespace trolleybot::nodes {

class EventSink {
 public:
  virtual ~EventSink() = default;
  /// A mission event at simulated time `t` [s] (a grasp, a failure and why).
  virtual void event(double t, const std::string& what) {
    (void)t;
    (void)what;
  }
  /// A progress line (every ExecutiveOptions::progress_period).
  virtual void progress(const std::string& line) { (void)line; }
  /// Whether trace lines are wanted (formatting them costs time).
  virtual bool tracing() const { return false; }
  /// A trace line: the robot's state every second, each safety-stop
  /// episode with its clearance, each target selection with its groups.
  virtual void trace(const std::string& line) { (void)line; }
};

}  // namespace trolleybot::nodes
