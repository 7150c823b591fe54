#pragma once
/// A planned path: poses about every 0.1 m, each with the direction it was
/// reached in.

#include "common/geometry.h"

namespace trolleybot::skills {

struct PathPose {
  Pose2 pose;
  bool reverse = false;  ///< driven backwards into this pose
};

}  // namespace trolleybot::skills
