#include "hw/ros/pose_buffer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace trolleybot::hw::ros {

Eigen::Isometry3d interpolate(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double s) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  const Eigen::Quaterniond qa(a.rotation()), qb(b.rotation());
  out.linear() = qa.slerp(s, qb).toRotationMatrix();
  out.translation() = a.translation() + s * (b.translation() - a.translation());
  return out;
}

PoseBuffer::Added PoseBuffer::add(double t, const Eigen::Isometry3d& received) {
  if (!std::isfinite(t) || !received.matrix().allFinite()) return Added::kNotFinite;
  Eigen::Isometry3d pose = correction_ * received;
  if (!poses_.empty() && t <= poses_.back().t) return Added::kOutOfOrder;
  Added result = Added::kOk;
  if (!poses_.empty()) {
    const Stamped& prev = poses_.back();
    const double dt = t - prev.t;
    const double moved = (pose.translation() - prev.pose.translation()).norm();
    const double turned = Eigen::AngleAxisd(prev.pose.rotation().transpose() * pose.rotation()).angle();
    if (moved > options_.max_speed * dt + options_.jump_distance ||
        turned > options_.max_yaw_rate * dt + options_.jump_angle) {
      ++segment_;
      ++jumps_;
      last_jump_ = t;
      char buf[160];
      std::snprintf(buf, sizeof buf, "odometry jumped %.2f m and %.1f deg in %.3f s at t=%.3f%s", moved,
                    turned * 180.0 / M_PI, dt, t, options_.absorb_jumps ? " (absorbed: the map frame continues)" : "");
      jump_text_ = buf;
      result = Added::kJump;
      if (options_.absorb_jumps) {
        correction_ = prev.pose * received.inverse();
        pose = prev.pose;
      }
    }
  }
  poses_.push_back({t, pose, segment_});
  while (poses_.size() > 2 && poses_.front().t < t - options_.history) poses_.pop_front();
  return result;
}

std::optional<Eigen::Isometry3d> PoseBuffer::at(double t) const {
  if (poses_.empty() || !std::isfinite(t) || t < poses_.front().t) return std::nullopt;
  if (t >= poses_.back().t) {
    if (t - poses_.back().t > options_.max_extrapolation) return std::nullopt;
    if (t == poses_.back().t || poses_.size() < 2) return poses_.back().pose;
    const Stamped& a = poses_[poses_.size() - 2];
    const Stamped& b = poses_.back();
    if (a.segment != b.segment) return b.pose;
    return interpolate(a.pose, b.pose, (t - a.t) / (b.t - a.t));  // s > 1: constant velocity
  }
  const auto hi = std::upper_bound(poses_.begin(), poses_.end(), t, [](double v, const Stamped& s) { return v < s.t; });
  const Stamped& b = *hi;
  const Stamped& a = *(hi - 1);
  if (a.segment != b.segment) return std::nullopt;  // across a jump
  return interpolate(a.pose, b.pose, (t - a.t) / (b.t - a.t));
}

}  // namespace trolleybot::hw::ros
