#pragma once
/// `trolleybot map --bag FILE.bag`: the hybrid map from a recorded bag
/// (rosbag's C++ API): the odometry read first, then every cloud through
/// the same ingest as the robot (hw/ros/cloud_ingest.h) into the mapper.

#include "apps/cli_args.h"

namespace trolleybot::apps {

/// Builds the map from the bag in `--bag`; the same layers and pictures as
/// `trolleybot map` on a simulated sweep (no ground truth: the map alone).
int mapFromBag(const CliArgs& a);

}  // namespace trolleybot::apps
