#pragma once
/// OMPL's asymptotically optimal sampling planners — RRT* (Karaman &
/// Frazzoli 2011) and BIT* (Gammell et al. 2015) — on Reeds–Shepp curves with
/// Hybrid A*'s own clearance check, for comparison (bench/planner_bench,
/// `trolleybot plan --planner rrtstar|bitstar`). They are bounded by a
/// wall-clock budget, as OMPL's planners are: not for the mission, whose
/// decisions must not depend on timing.

#include <cstdint>
#include <string>

#include "skills/planning/hybrid_astar.h"

namespace trolleybot::skills {

struct SamplingPlannerOptions {
  enum class Kind { kRrtStar, kBitStar };
  Kind kind = Kind::kBitStar;
  double seconds = 1.0;           ///< [s] OMPL's budget (the best path found by then)
  double check_resolution = 0.1;  ///< [m] validity checks along each motion
  double goal_tolerance = 0.05;   ///< [m, rad in the state metric] of the goal state
};

/// Plans from start to goal with the clearance `checker` applies (its
/// footprint, margin and turning radius). Statuses as Hybrid A*'s: found,
/// budget_exhausted (no exact solution within the time), start/goal blocked.
PlanResult planSampling(const HybridAStar& checker, const Pose2& start, const Pose2& goal,
                        const SamplingPlannerOptions& options = {});

}  // namespace trolleybot::skills
