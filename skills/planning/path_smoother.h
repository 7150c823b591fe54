#pragma once
/// A path smoother after Dolgov et al. 2010 (Sec. 3.2): gradient steps on
/// the positions of each direction segment — a pull towards straight
/// (x_{i-1} + x_{i+1} - 2·x_i) and, near obstacles, a push up the
/// footprint's clearance gradient — with the segment's ends and their
/// neighbours fixed (the start, the goal and every change of direction keep
/// their poses). An iteration is kept only if the whole segment still keeps
/// the clearance margin and the curvature bound, so the result is never
/// worse than the input on either.

#include <functional>
#include <string>
#include <vector>

#include "common/geometry.h"
#include "skills/planning/path.h"

namespace trolleybot::skills {

struct PathSmootherOptions {
  /// Off by default: on the planner's paths its chord headings next to the
  /// fixed poses turn faster than the planning limit allows per point (see
  /// docs/PERFORMANCE.md); it needs Dolgov's curvature term first.
  int iterations = 0;
  double smooth_weight = 0.25;    ///< the pull towards straight (at most 0.5)
  double obstacle_weight = 0.5;   ///< the push from obstacles
  double push_clearance = 0.15;   ///< [m] beyond the margin, where the push acts
  double curvature_slack = 1.05;  ///< the bound: max(the input's curvature, slack × the planning limit)
  bool isValid(std::string* why) const;
};

/// Smooths `path` in place; `clearance(pose)` is the footprint's clearance
/// (negative in collision), `margin` what every pose must keep, and
/// `max_curvature` the planning limit [1/m]. Returns the number of
/// direction segments changed.
int smoothPath(std::vector<PathPose>* path, const std::function<double(const Pose2&)>& clearance, double margin,
               double max_curvature, const PathSmootherOptions& options = {});

/// The largest Menger curvature of the path's positions over points about
/// `spacing` apart along it, within direction segments [1/m].
double maxPathCurvature(const std::vector<PathPose>& path, double spacing = 0.3);

}  // namespace trolleybot::skills
