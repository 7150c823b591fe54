#include "nodes/localizer.h"

#include <chrono>
#include <cmath>

namespace trolleybot::nodes {

namespace {
/// The inverse transform of `p`.
Pose2 inversePose(const Pose2& p) {
  const double c = std::cos(p.yaw), s = std::sin(p.yaw);
  return {-(c * p.x + s * p.y), -(-s * p.x + c * p.y), wrapAngle(-p.yaw)};
}

world_model::ScanMatchOptions matchOptions(const world_model::LocalizationOptions& o) {
  world_model::ScanMatchOptions m;
  m.search_xy = o.search_xy;
  m.search_yaw = o.search_yaw_deg * M_PI / 180.0;
  m.sigma = o.sigma;
  m.min_inliers = o.min_inliers;
  return m;
}
}  // namespace

Localizer::Localizer(const world_model::LocalizationOptions& options)
    : options_(options), matcher_(matchOptions(options)) {}

void Localizer::observe(Scan* scan, const world_model::HybridMap& map) {
  const Pose2 odom = scan->sensor_pose;
  if (options_.enabled && odom.isFinite() && map.scans >= options_.min_map_scans && (scans_++ % options_.every) == 0) {
    const auto t0 = std::chrono::steady_clock::now();
    if (field_scans_ != map.scans) {
      matcher_.setMap(map.walls);
      field_scans_ = map.scans;
    }
    ++stats_.matches;
    const world_model::ScanMatch m = matcher_.match(*scan, correct(odom));
    stats_.match_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    if (m.ok) {
      ++stats_.accepted;
      // The correction that would put this scan where it matched.
      const Pose2 target = m.pose.compose(inversePose(odom));
      const double dxy = (target.position() - correction_.position()).norm();
      const double dyaw = wrapAngle(target.yaw - correction_.yaw);
      stats_.largest_offset = std::max(stats_.largest_offset, dxy);
      if (dxy > options_.min_offset || std::abs(dyaw) > options_.min_offset_deg * M_PI / 180.0) {
        // Two matches in a row that agree (within half the dead band): one
        // match alone may be a wrong one (a glass wall, a crowd).
        const bool agrees =
            pending_ && (pending_->position() - target.position()).norm() < 0.5 * options_.min_offset &&
            std::abs(wrapAngle(pending_->yaw - target.yaw)) < 0.5 * options_.min_offset_deg * M_PI / 180.0;
        if (agrees) {
          const Pose2 mean{0.5 * (pending_->x + target.x), 0.5 * (pending_->y + target.y),
                           wrapAngle(pending_->yaw + 0.5 * wrapAngle(target.yaw - pending_->yaw))};
          const double g = options_.gain;
          correction_ = {correction_.x + g * (mean.x - correction_.x), correction_.y + g * (mean.y - correction_.y),
                         wrapAngle(correction_.yaw + g * wrapAngle(mean.yaw - correction_.yaw))};
          ++stats_.applied;
          pending_.reset();
        } else {
          pending_ = target;
        }
      } else {
        pending_.reset();
      }
    } else {
      stats_.last_rejection = m.why;
      pending_.reset();
    }
  }
  scan->sensor_pose = correct(odom);
}

void Localizer::save(ArchiveWriter& w) const {
  w.section("localizer");
  w.pose(correction_);
  w.i64(scans_);
  for (int v : {stats_.matches, stats_.accepted, stats_.applied}) w.i32(v);
  w.f64(stats_.largest_offset);
}

void Localizer::load(ArchiveReader& r) {
  r.section("localizer");
  correction_ = r.pose("odometry correction");
  scans_ = r.range("localizer scans", 0, INT64_MAX);
  for (int* v : {&stats_.matches, &stats_.accepted, &stats_.applied}) *v = r.i32("localizer count");
  stats_.largest_offset = r.finite("largest offset");
  field_scans_ = -1;
}

}  // namespace trolleybot::nodes
