#include "nodes/localizer.h"

#include <chrono>
#include <cmath>
#include <cstdio>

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

/// The re-alignment's search: wider, on a coarser grid (the fine stage
/// refines it as for every match).
world_model::ScanMatchOptions wideOptions(const world_model::LocalizationOptions& o) {
  world_model::ScanMatchOptions m = matchOptions(o);
  m.search_xy = o.realign_xy;
  m.search_yaw = o.realign_yaw_deg * M_PI / 180.0;
  m.step_xy = 0.1;
  m.step_yaw = 0.5 * M_PI / 180.0;
  return m;
}
}  // namespace

Localizer::Localizer(const world_model::LocalizationOptions& options)
    : options_(options), matcher_(matchOptions(options)), wide_(wideOptions(options)) {}

void Localizer::beginRealignment(const Pose2& prior, const Pose2& odom) {
  correction_ = prior.compose(inversePose(odom));
  pending_.reset();
  realign_left_ = options_.realign_scans;
  realign_failure_.clear();
  stats_.realign.clear();
  stats_.realign_scans = 0;
}

bool Localizer::observe(Scan* scan, const world_model::HybridMap& map) {
  const Pose2 odom = scan->sensor_pose;
  if (realign_left_ > 0) {
    scan->sensor_pose = correct(odom);
    if (!odom.isFinite()) return false;
    const auto t0 = std::chrono::steady_clock::now();
    // While re-aligning, field_scans_ is the wide matcher's field; the
    // usual matcher builds its own once the re-alignment has ended.
    if (field_scans_ != map.scans) {
      wide_.setMap(map.walls);
      field_scans_ = map.scans;
    }
    ++stats_.realign_scans;
    const world_model::ScanMatch m = wide_.match(*scan, correct(odom));
    stats_.match_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    if (m.ok && m.constrained_x && m.constrained_y) {
      // Where the robot is: the pose found, the scan's sensor there.
      const Pose2 before = correct(odom);
      correction_ = m.pose.compose(inversePose(odom));
      const Pose2 after = correct(odom);
      stats_.realign = "done";
      stats_.realign_offset = (after.position() - before.position()).norm();
      stats_.realign_offset_deg = std::abs(wrapAngle(after.yaw - before.yaw)) * 180.0 / M_PI;
      realign_left_ = 0;
      field_scans_ = -1;
      scan->sensor_pose = after;
      return true;
    }
    char buf[160];
    std::snprintf(buf, sizeof buf, "score %.2f, %.0f %% of %d returns near a wall", m.score, 100.0 * m.inliers,
                  m.points);
    const std::string why = !m.ok ? m.why + " (" + buf + ")"
                                  : std::string("the scan does not fix the pose ") +
                                        (m.constrained_x ? "along y" : "along x") + " (" + buf + ")";
    stats_.last_rejection = why;
    if (--realign_left_ == 0) {
      field_scans_ = -1;
      stats_.realign = "failed";
      realign_failure_ = "cannot re-align the restarted odometry with the saved map within " +
                         std::to_string(options_.realign_scans) + " scans: " + why;
    }
    return false;
  }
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
  return true;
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
