#include "skills/control/path_follower.h"

#include "skills/target_options.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/errors.h"
#include "common/text.h"

namespace trolleybot::skills {

const char* toString(FollowResult::Status s) {
  switch (s) {
    case FollowResult::Status::kFollowing: return "following";
    case FollowResult::Status::kReached: return "reached";
    case FollowResult::Status::kOffPath: return "off_path";
    case FollowResult::Status::kControllerFailed: return "controller_failed";
    case FollowResult::Status::kStalled: return "stalled";
  }
  return "?";
}

bool PathFollowerOptions::isValid(std::string* why) const {
  // The option table is the one range check (skills/target_options.cpp).
  return skillsFollowerOptionTable().check(*this, why);
}

PathFollower::PathFollower(const VehicleGeometry& vehicle, const NmpcOptions& nmpc, const PathFollowerOptions& options)
    : vehicle_(vehicle), options_(options), nmpc_(vehicle, nmpc) {
  std::string why;
  if (!options_.isValid(&why)) throw InputError("path follower options", why);
}

void PathFollower::setPath(const std::vector<PathPose>& path, const std::vector<double>& clearance) {
  path_ = path;
  clearance_ = clearance.size() == path.size() ? clearance : std::vector<double>{};
  segment_ = 0;
  nearest_ = 0;
  stalled_ = 0;
  stall_progress_ = -1.0;
  wheel_set_ = false;
  nmpc_.reset();
  hold_ = 0;
  computeProfile();
}

void PathFollower::computeProfile() {
  const size_t n = path_.size();
  s_.assign(n, 0.0);
  speed_.assign(n, 0.0);
  steer_.assign(n, 0.0);
  segment_end_ = directionSegmentEnds(path_);
  if (n == 0) return;
  for (size_t i = 1; i < n; ++i) s_[i] = s_[i - 1] + (path_[i].pose.position() - path_[i - 1].pose.position()).norm();
  const NmpcOptions& o = nmpc_.options();
  for (size_t i = 0; i < n; ++i) {
    const bool rev = i + 1 < n ? path_[i + 1].reverse : path_[i].reverse;
    double v = rev ? o.max_reverse_speed : o.max_speed;
    // Curvature from the heading change over the neighbouring points.
    if (i > 0 && i + 1 < n) {
      const double ds = s_[i + 1] - s_[i - 1];
      const double dth = std::atan2(std::sin(path_[i + 1].pose.yaw - path_[i - 1].pose.yaw),
                                    std::cos(path_[i + 1].pose.yaw - path_[i - 1].pose.yaw));
      const double kappa = ds > 1e-6 ? std::abs(dth) / ds : 0.0;
      if (kappa > 1e-6) v = std::min(v, std::sqrt(options_.max_lateral_accel / kappa));
      // The wheel angle that drives this curvature (signed; reversing
      // flips the sign of the heading change per metre driven forward).
      const double signed_kappa = ds > 1e-6 ? dth / ds * (rev ? -1.0 : 1.0) : 0.0;
      steer_[i] = std::atan(signed_kappa * vehicle_.wheelbase);
    }
    if (!clearance_.empty()) {
      const double vmax = rev ? o.max_reverse_speed : o.max_speed;
      const double slow = std::min(vmax, options_.clearance_slow_speed);
      const double share = std::clamp(clearance_[i] / options_.clearance_full_speed, 0.0, 1.0);
      v = std::min(v, slow + (vmax - slow) * share);
    }
    speed_[i] = v;
  }
  // The ends of the path and of its segments have no curvature of their
  // own (it would be measured across the change of direction): they take
  // their neighbour's inside the segment.
  if (n >= 2) {
    steer_[0] = steer_[1];
    steer_[n - 1] = steer_[n - 2];
  }
  for (size_t end : segment_end_)
    if (end > 0 && end + 1 < n) steer_[end] = steer_[end - 1];
  // Where the curvature changes, the wheel must turn in time: over each
  // stretch of 0.3 m (a motion primitive), at most steer_rate_fraction of
  // the steering rate, v <= rate·ds / |Δδ|, but not below min_turn_speed
  // (a crawl would stall; the error it costs is within the margin).
  for (size_t i = 0; i + 1 < n; ++i) {
    size_t j = i + 1;
    while (j + 1 < n && s_[j] - s_[i] < 0.3) ++j;
    const double d_steer = std::abs(steer_[j] - steer_[i]);
    if (d_steer < 1e-6) continue;
    const double v =
        std::max(options_.min_turn_speed, options_.steer_rate_fraction * o.max_steer_rate * (s_[j] - s_[i]) / d_steer);
    for (size_t k = i; k <= j; ++k) speed_[k] = std::min(speed_[k], v);
  }
  // Stop at the end of every segment, and brake in time for every limit
  // ahead: backwards, v_i <= sqrt(v_{i+1}² + 2·b·ds).
  for (size_t end : segment_end_) speed_[end] = 0.0;
  for (size_t i = n - 1; i-- > 0;) {
    const bool segment_end = std::find(segment_end_.begin(), segment_end_.end(), i) != segment_end_.end();
    if (segment_end) continue;
    speed_[i] =
        std::min(speed_[i], std::sqrt(speed_[i + 1] * speed_[i + 1] + 2.0 * options_.stop_decel * (s_[i + 1] - s_[i])));
  }
}

Pose2 PathFollower::poseAt(double s) const {
  if (path_.empty()) return {};
  if (s <= s_.front()) return path_.front().pose;
  if (s >= s_.back()) return path_.back().pose;
  const size_t j = static_cast<size_t>(std::upper_bound(s_.begin(), s_.end(), s) - s_.begin());
  const size_t i = j - 1;
  const double t = s_[j] > s_[i] ? (s - s_[i]) / (s_[j] - s_[i]) : 0.0;
  const Pose2& a = path_[i].pose;
  const Pose2& b = path_[j].pose;
  const double dyaw = std::atan2(std::sin(b.yaw - a.yaw), std::cos(b.yaw - a.yaw));
  return {a.x + t * (b.x - a.x), a.y + t * (b.y - a.y), a.yaw + t * dyaw};
}

FollowResult PathFollower::update(const VehicleState& state) {
  FollowResult r = step(state);
  // A stall: the vehicle at rest, the command keeping it at rest, and the
  // projection not moving.
  // Turning the wheel in place is bounded by the steering rate (about a
  // second lock to lock), so 3 s at rest count as a stall whatever the wheel
  // does.
  const bool idle = std::abs(state.speed) < 0.02 && std::abs(r.command.speed) < 0.02;
  if (r.status == FollowResult::Status::kFollowing && idle && std::abs(r.progress - stall_progress_) < 0.02) {
    ++stalled_;
  } else {
    stalled_ = 0;
    stall_progress_ = r.progress;
  }
  return r;
}

FollowResult PathFollower::step(const VehicleState& state) {
  FollowResult r;
  const NmpcOptions& o = nmpc_.options();
  if (path_.empty()) {
    r.status = FollowResult::Status::kReached;
    r.reason = "no path";
    return r;
  }
  if (!state.pose.isFinite()) {
    r.status = FollowResult::Status::kControllerFailed;
    r.reason = "the vehicle state is not finite";
    return r;
  }
  // Project onto the current segment, searching forward from the last projection.
  const size_t seg_end = segment_end_[segment_];
  const size_t seg_begin = segment_ == 0 ? 0 : segment_end_[segment_ - 1];
  nearest_ = std::clamp(nearest_, seg_begin, seg_end);
  double best = std::numeric_limits<double>::infinity();
  size_t best_i = nearest_;
  for (size_t i = nearest_; i <= seg_end; ++i) {
    const double d = (path_[i].pose.position() - state.pose.position()).norm();
    if (d < best) {
      best = d;
      best_i = i;
    }
    if (s_[i] - s_[nearest_] > 3.0) break;  // a window ahead is enough at 10-20 Hz
  }
  nearest_ = best_i;
  r.cross_track = best;
  r.progress = s_[nearest_];
  r.remaining = s_.back() - r.progress;
  const Pose2& end = path_[seg_end].pose;
  const double to_end = (end.position() - state.pose.position()).norm();
  const bool last = segment_ + 1 == segment_end_.size();
  if (last && to_end < options_.goal_position_tolerance &&
      std::abs(std::atan2(std::sin(end.yaw - state.pose.yaw), std::cos(end.yaw - state.pose.yaw))) <
          options_.goal_heading_tolerance &&
      std::abs(state.speed) < 0.05) {
    r.status = FollowResult::Status::kReached;
    r.command = {0.0, state.steer};
    r.remaining = 0.0;
    return r;
  }
  // A change of direction is reached when the vehicle has stopped at it, or
  // has stopped with its projection at the segment's last point (a cusp
  // cannot be reached more exactly than the bicycle can move sideways).
  // At a cusp both segments share the tangent, so a vehicle stopped on the
  // path short of it is also on the next segment's line: when it has stood
  // still for half a second within 0.4 m along the path (the controller's
  // stopping error on the tightest curves), the change of direction is taken.
  const bool at_cusp = to_end < options_.cusp_tolerance ||
                       (stalled_ >= 10 && s_[seg_end] - s_[nearest_] < 0.4 && best < options_.cusp_tolerance);
  if (!last && at_cusp && std::abs(state.speed) < 0.05) {
    ++segment_;  // the change of direction: on to the next segment
    nearest_ = seg_end;
    wheel_set_ = false;
    nmpc_.reset();
    hold_ = 0;
  }
  // Stopped at the end of the path but not within the tolerances: the
  // controller cannot do better from here (a re-plan can).
  // Standing still by choice without progress (at the end outside the
  // tolerances, or short of a change of direction): the controller cannot do
  // better from here, a re-plan can. Never a wait without end.
  if (stalled_ >= (last && nearest_ + 1 >= path_.size() ? 20 : 60)) {
    r.status = FollowResult::Status::kStalled;
    const double heading_error =
        std::abs(std::atan2(std::sin(end.yaw - state.pose.yaw), std::cos(end.yaw - state.pose.yaw)));
    r.reason = "stopped " + fixed(to_end, 2) + " m and " + fixed(heading_error, 2) + " rad from the end of the " +
               (last ? std::string("path") : std::string("direction segment")) + " without progress";
    r.command = {0.0, state.steer};
    return r;
  }
  if (best > options_.max_cross_track) {
    r.status = FollowResult::Status::kOffPath;
    r.reason = "the vehicle is " + std::to_string(best) + " m from the path";
    r.command = {0.0, state.steer};
    return r;
  }
  // The reference: N steps along the profile from the projection, stopping
  // at the segment's end (it is reached at speed 0 and held there).
  const size_t cur_end = segment_end_[segment_];
  // The direction is the current segment's (the flag of its first point
  // after its start), whatever point the projection found.
  const size_t cur_begin = segment_ == 0 ? 0 : segment_end_[segment_ - 1];
  const bool reverse = path_[std::min(path_.size() - 1, cur_begin + 1)].reverse;
  // From rest, turn the wheel to the path's angle before moving off (at a
  // start or a change of direction the path may begin with a full lock the
  // other way; driving while the wheel turns would leave the path).
  const size_t ahead = std::min(path_.size() - 1, nearest_ + 2);
  const double wheel = std::clamp(steer_[ahead], -vehicle_.max_steer, vehicle_.max_steer);
  // Only once per segment: afterwards the controller owns the wheel (it may
  // want another angle than the path's at rest, and the two must not fight).
  if (!wheel_set_ && std::abs(state.speed) < 0.05 && std::abs(wheel - state.steer) > 0.05) {
    r.command = {0.0, wheel};
    nmpc_.reset();
    hold_ = 0;
    return r;
  }
  wheel_set_ = true;
  // Between solves (solve_every) the last one's command holds: its input is
  // meant for the NMPC's whole dt.
  if (hold_ > 0) {
    --hold_;
    r.command = held_;
    return r;
  }
  // The reference speed starts from the vehicle's own and rises at most at
  // start_accel: from rest (a start, a change of direction) the controller
  // has time to turn the wheel before the robot moves on.
  std::vector<ReferencePoint> ref;
  double s = s_[nearest_];
  const double s_end = s_[cur_end];
  double v = std::abs(state.speed);
  // The profile's speed over the point before `at`; the segment's first
  // point is the previous segment's stop, so the segment starts at its
  // second point's speed (else a start at a change of direction would creep
  // at the ramp's minimum).
  auto profileAt = [&](double at) {
    size_t i = static_cast<size_t>(std::upper_bound(s_.begin(), s_.end(), at) - s_.begin()) - 1;
    if (segment_ > 0) i = std::max(i, cur_begin + 1);
    return speed_[std::min(i, path_.size() - 1)];
  };
  for (int k = 1; k <= o.horizon; ++k) {
    v = std::min(v + options_.start_accel * o.dt, std::max(profileAt(s), 0.05));
    s = std::min(s_end, s + v * o.dt);
    const double vk = s >= s_end - 1e-9 ? 0.0 : std::min(v, profileAt(s));
    ref.push_back({poseAt(s), reverse ? -vk : vk});
  }
  const NmpcResult c = nmpc_.solve(state, ref);
  r.controller = c.status;
  r.command = c.command;
  if (!c.ok()) {
    r.status = FollowResult::Status::kControllerFailed;
    r.reason = c.reason;
  } else {
    held_ = c.command;
    hold_ = options_.solve_every - 1;
  }
  return r;
}

}  // namespace trolleybot::skills
