#include "apps/ros/bag_map.h"

#include <cstdio>
#include <filesystem>

#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/PointCloud2.h>

#include "apps/params.h"
#include "common/errors.h"
#include "eval/layout_eval.h"
#include "hw/ros/cloud_ingest.h"
#include "hw/ros/pose_buffer.h"
#include "hw/ros/ros_robot.h"
#include "world_model/hybrid_mapper.h"

namespace trolleybot::apps {

int mapFromBag(const CliArgs& a) {
  const Params p = loadParams(a.get("--params"), a.all("--set"));
  const std::string file = a.get("--bag");
  const std::string cloud_topic = a.get("--cloud-topic", "/ouster/points");
  const std::string odom_topic = a.get("--odom-topic", "/Odometry");
  const std::string out = a.get("-o", "out/map");
  if (!std::filesystem::is_regular_file(file)) throw InputError("--bag", "'" + file + "' is not a file");
  rosbag::Bag bag;
  try {
    bag.open(file, rosbag::bagmode::Read);
  } catch (const std::exception& e) {
    throw InputError("--bag", "'" + file + "' is not a readable bag: " + e.what());
  }
  // All the odometry first: every cloud then finds the poses over its sweep.
  hw::ros::PoseBufferOptions po;
  po.history = 1e12;
  hw::ros::PoseBuffer odom(po);
  long odometry = 0, refused_odometry = 0;
  for (const rosbag::MessageInstance& m : rosbag::View(bag, rosbag::TopicQuery(odom_topic))) {
    const nav_msgs::Odometry::ConstPtr o = m.instantiate<nav_msgs::Odometry>();
    if (!o) throw InputError("--odom-topic", odom_topic + " does not hold nav_msgs/Odometry in " + file);
    odometry += odom.add(o->header.stamp.toSec(), hw::ros::isometryOf(o->pose.pose)) == hw::ros::PoseBuffer::Added::kOk;
    refused_odometry += odom.empty() ? 1 : 0;
  }
  if (odometry == 0) throw InputError("--odom-topic", "no odometry on " + odom_topic + " in " + file);
  hw::ros::CloudIngestOptions io;
  io.sensor_height = p.robot.lidar.height;
  io.max_range = p.sim.lidar.max_range;
  const Eigen::Isometry3d body_to_lidar = Eigen::Isometry3d::Identity();
  world_model::HybridMapper mapper(p.world_model, p.robot);
  long clouds = 0, refused = 0;
  std::string first_error, layout;
  std::filesystem::create_directories(out);
  for (const rosbag::MessageInstance& m : rosbag::View(bag, rosbag::TopicQuery(cloud_topic))) {
    const sensor_msgs::PointCloud2::ConstPtr c = m.instantiate<sensor_msgs::PointCloud2>();
    if (!c) throw InputError("--cloud-topic", cloud_topic + " does not hold sensor_msgs/PointCloud2 in " + file);
    ++clouds;
    const hw::ros::CloudIngestResult r = hw::ros::cloudToScan(
        *c,
        [&](double t) -> std::optional<Eigen::Isometry3d> {
          const auto b = odom.at(t);
          if (!b) return std::nullopt;
          return *b * body_to_lidar;
        },
        io);
    if (!r.scan) {
      if (first_error.empty()) first_error = r.error;
      ++refused;
      continue;
    }
    if (layout.empty()) layout = r.layout.describe();
    mapper.update(*r.scan, false);
    if (!a.flag("--quiet") && mapper.map().scans % 100 == 0)
      std::printf("  %d scans mapped: rooms %zu, frontiers %zu, proposals %zu\n", mapper.map().scans,
                  mapper.map().rooms.size(), mapper.map().frontiers.size(), mapper.map().proposals.size());
  }
  if (clouds == 0) throw InputError("--cloud-topic", "no cloud on " + cloud_topic + " in " + file);
  mapper.updateLayout();
  const world_model::HybridMap& map = mapper.map();
  eval::writeHybridMapPng(map, "the hybrid map from " + std::filesystem::path(file).filename().string(),
                          out + "/map.png");  // no ground truth: the map alone
  mapper.save(out + "/map");
  std::printf("bag: %s\ncloud layout: %s\nclouds: %ld (%ld refused%s%s)\nodometry: %ld\n", file.c_str(), layout.c_str(),
              clouds, refused, first_error.empty() ? "" : ", the first: ", first_error.c_str(), odometry);
  std::printf("scans: %d\nrooms: %zu\nfrontiers: %zu\nproposals: %zu\n", map.scans, map.rooms.size(),
              map.frontiers.size(), map.proposals.size());
  std::printf("wrote %s/map.png and the saved map in %s/map\n", out.c_str(), out.c_str());
  return 0;
}

}  // namespace trolleybot::apps
