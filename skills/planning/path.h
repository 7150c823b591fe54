#pragma once
/// A planned path: poses about every 0.1 m, each with the direction it was
/// reached in.

#include <cstddef>
#include <vector>

#include "common/geometry.h"

namespace trolleybot::skills {

struct PathPose {
  Pose2 pose;
  bool reverse = false;  ///< driven backwards into this pose
};

/// The index of the last pose of each direction segment: every change of
/// direction (a pose reached one way whose successor is reached the other),
/// then the path's last pose. Empty for an empty path.
inline std::vector<size_t> directionSegmentEnds(const std::vector<PathPose>& path) {
  std::vector<size_t> ends;
  if (path.empty()) return ends;
  for (size_t i = 1; i + 1 < path.size(); ++i)
    if (path[i + 1].reverse != path[i].reverse) ends.push_back(i);
  ends.push_back(path.size() - 1);
  return ends;
}

}  // namespace trolleybot::skills
