#pragma once
/// An oracle coverage sweep on ground truth: move to the nearest reachable
/// floor the LiDAR has not seen yet, until coverage reaches a target. The base
/// is placed along a ground-truth path at max speed (Simulator::stepTo), not
/// driven through the bicycle dynamics: driving is the planner and NMPC's job. It is
/// the simulator's own demo and test driver, and an upper reference for the
/// exploration benchmark (it knows the map; the mission does not).

#include <functional>

#include "hw/sim/simulator.h"

namespace trolleybot::hw::sim {

struct SweepResult {
  double coverage = 0.0;  ///< final fraction of reachable floor seen
  double time = 0.0;      ///< [s] simulated
  int goals = 0;
  int collisions = 0;
  bool reached_target = false;
};

/// Drives `sim` until coverage >= target or `max_time` simulated seconds pass,
/// or `keep_going` (checked after every progress call) returns false.
/// `progress` is called about once per simulated `progress_period` seconds.
SweepResult runCoverageSweep(Simulator& sim, double max_time, double target = 0.99,
                             const std::function<void(const Simulator&)>& progress = {}, double progress_period = 10.0,
                             const std::function<bool(const Simulator&)>& keep_going = {});

}  // namespace trolleybot::hw::sim
