#include "nodes/safety_guard.h"

#include <cmath>
#include <cstdio>
#include <unordered_map>

#include "world_model/cloud_segmenter.h"

namespace trolleybot::nodes {

namespace {
/// [rad] the base turns this much after a grasp before the held load is
/// fitted to the returns that stayed put: at 1 m from the axle a wall's
/// return moves 17 cm in the base frame, far beyond the 3 cm it is matched
/// within.
constexpr double kFitTurn = 10.0 * M_PI / 180.0;
}  // namespace

std::vector<Vec2> persistentReturns(const std::vector<Vec2>& before, const std::vector<Vec2>& now, double radius) {
  // A hash of `before` by cells of `radius`: a match lies in the 3 × 3 cells about a return.
  std::unordered_map<uint64_t, std::vector<Vec2>> cells;
  auto key = [](int64_t ix, int64_t iy) {
    return (static_cast<uint64_t>(static_cast<uint32_t>(ix)) << 32) | static_cast<uint32_t>(iy);
  };
  for (const Vec2& b : before)
    cells[key(static_cast<int64_t>(std::floor(b.x() / radius)), static_cast<int64_t>(std::floor(b.y() / radius)))]
        .push_back(b);
  std::vector<Vec2> out;
  for (const Vec2& q : now) {
    const int64_t ix = static_cast<int64_t>(std::floor(q.x() / radius)),
                  iy = static_cast<int64_t>(std::floor(q.y() / radius));
    bool kept = false;
    for (int64_t dy = -1; dy <= 1 && !kept; ++dy)
      for (int64_t dx = -1; dx <= 1 && !kept; ++dx) {
        const auto it = cells.find(key(ix + dx, iy + dy));
        if (it == cells.end()) continue;
        for (const Vec2& b : it->second)
          if ((b - q).squaredNorm() <= radius * radius) {
            kept = true;
            break;
          }
      }
    if (kept) out.push_back(q);
  }
  return out;
}

SafetyGuard::SafetyGuard(MissionContext& context) : ctx_(context), patience_(context.skills.safety.stop_patience) {}

void SafetyGuard::takeScan(const Scan& raw) {
  prepare(raw);
  scan_ = raw;
}

void SafetyGuard::prepare(const Scan& raw) {
  holding_ = ctx_.holding();
  Scan scan = raw;
  const world_model::MapperOptions& mo = ctx_.mapper.options().mapper;
  // The body by its box; the load by its outline where the grasp put it,
  // grown by the allowance and 1 cm (not by the mapper's self_mask_margin:
  // a wall that near the load is what the check is for).
  world_model::maskSelf(&scan, ctx_.model, false, 0.0, mo.body_mask_margin);
  parts_ = {ctx_.model.base.footprint()};
  Polygon2 load_mask;
  if (!holding_) {
    load_fitted_ = false;
    load_first_.reset();
  }
  const double top = ctx_.model.base.body_height;
  const double load_top = ctx_.model.gripper.load_height + 0.03;
  const double lidar_x = ctx_.model.lidar.x;
  const world_model::ScanToMap to_map(scan);
  if (holding_ && !load_fitted_ && ctx_.skills.safety.fit_load) {
    // The load where its own returns put it, once per grasp (the grasp's
    // estimate is the camera's, in the drifting frame). A wall just ahead
    // of the load looks like its front rail in one scan; across a turn of
    // the base it moves and the load does not, so the fit waits for one.
    const GripperModel& g = ctx_.model.gripper;
    const Polygon2 near = ctx_.trolleyFootprint(ctx_.held_load, 0.3);
    std::vector<Vec2> returns;
    for (size_t i = 0; i < scan.points.size(); ++i) {
      if (!(scan.range[i] > 0.0f) || scan.range[i] > 3.0f) continue;
      const Eigen::Vector3f& p = scan.points[i];
      const double z = to_map(p).z();
      if (z < 0.08 || z > load_top) continue;
      const Vec2 q(p.x() + lidar_x, p.y());
      if (pointInPolygon(near, q)) returns.push_back(q);
    }
    if (!load_first_) {
      load_first_ = std::move(returns);
      load_first_yaw_ = scan.sensor_pose.yaw;
    } else if (std::abs(wrapAngle(scan.sensor_pose.yaw - load_first_yaw_)) >= kFitTurn) {
      load_fitted_ = true;
      // 3 cm: the returns' range noise on both scans, and the load's sway in the gripper.
      const std::vector<Vec2> own = persistentReturns(*load_first_, returns, 0.03);
      load_first_.reset();
      const double margin = ctx_.skills.safety.load_allowance + 0.01;
      const Pose2 fitted =
          fitHeldLoad(own, ctx_.held_load, g.position_tolerance + 0.05, g.heading_tolerance + 2.0 * M_PI / 180.0, 15,
                      [&](const Pose2& at) { return ctx_.trolleyFootprint(at, margin); });
      if ((fitted.position() - ctx_.held_load.position()).norm() > 0.01) {
        char buf[160];
        std::snprintf(buf, sizeof buf,
                      "the held load fitted to its returns: %.2f m and %.1f° from the grasp's estimate",
                      (fitted.position() - ctx_.held_load.position()).norm(),
                      std::abs(wrapAngle(fitted.yaw - ctx_.held_load.yaw)) * 180.0 / M_PI);
        ctx_.log(buf);
      }
      ctx_.held_load = fitted;
    }
  }
  if (holding_) {
    const double allowance = ctx_.skills.safety.load_allowance;
    parts_.push_back(ctx_.trolleyFootprint(ctx_.held_load, allowance));
    load_mask = ctx_.trolleyFootprint(ctx_.held_load, allowance + 0.01);
  }
  points_.clear();
  view_points_.clear();
  low_points_.clear();
  const double low = ctx_.skills.manipulation.approach_contact_below;
  // Within 3 m (what one period and a stop can reach), above the floor's
  // 8 cm and below the body's top; the view's out to the camera's range
  // from where it sits, and a metre for the trolley's far end.
  const float view =
      static_cast<float>(ctx_.model.camera.range + std::abs(ctx_.model.gripper.offset - ctx_.model.lidar.x) + 1.0);
  for (size_t i = 0; i < scan.points.size(); ++i) {
    if (!(scan.range[i] > 0.0f) || scan.range[i] > std::max(view, 3.0f)) continue;
    const Eigen::Vector3f& p = scan.points[i];
    const Eigen::Vector3d m = to_map(p);
    if (m.z() < 0.08 || m.z() > top) continue;
    if (holding_ && m.z() <= load_top && pointInPolygon(load_mask, Vec2(p.x() + lidar_x, p.y()))) continue;
    view_points_.push_back(m.head<2>());
    if (scan.range[i] > 3.0f) continue;
    points_.push_back(m.head<2>());
    if (m.z() < low) low_points_.push_back(m.head<2>());
  }
}

skills::ControlCommand SafetyGuard::filter(const skills::ControlCommand& cmd, double period) {
  if (scan_ && holding_ != ctx_.holding()) prepare(*scan_);
  // Blind: no frame for scan_timeout. A stop, not an obstacle (patience untouched).
  const double timeout = ctx_.skills.safety.scan_timeout;
  if (scan_ && ctx_.now - scan_->stamp > timeout && std::abs(cmd.speed) > 0.0) {
    if (!blind_) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "no LiDAR frame for %.1f s: stopped until one arrives, in %s", timeout,
                    ctx_.active_node.c_str());
      ctx_.log(buf);
    }
    blind_ = true;
    ++blind_stops_;
    return {0.0, cmd.steer};
  }
  blind_ = false;
  SafetyCheckInput in;
  in.pose = ctx_.state.pose;
  in.period = period;
  in.margin = ctx_.skills.safety.margin;
  in.points = &points_;
  in.ignore = &ctx_.safety_ignore;
  // The final approach ignores the approached trolley (the gripper goes to
  // its handle), but not its frame once the bumper is nearly on it: a
  // guarded move that ends there, arrived (ApproachTrolley).
  const double contact = ctx_.skills.manipulation.approach_contact;
  if (!ctx_.safety_ignore.empty() && contact > 0.0 && cmd.speed > 0.0) {
    std::vector<Vec2> frame;
    for (const Vec2& p : low_points_)
      for (const Polygon2& area : ctx_.safety_ignore)
        if (pointInPolygon(area, p)) {
          frame.push_back(p);
          break;
        }
    SafetyCheckInput touch = in;
    touch.margin = contact;
    touch.points = &frame;
    touch.ignore = nullptr;
    if (!frame.empty() && commandUnsafe(ctx_.model.base, parts_, touch, cmd)) {
      ctx_.approach_touch = true;
      return {0.0, cmd.steer};
    }
  }
  if (!commandUnsafe(ctx_.model.base, parts_, in, cmd)) return cmd;
  const skills::VehicleState& s = ctx_.state;
  char buf[160];
  std::snprintf(buf, sizeof buf, "safety stop at (%.2f, %.2f, %.2f), command %.2f m/s, in %s", s.pose.x, s.pose.y,
                s.pose.yaw, cmd.speed, ctx_.active_node.c_str());
  if (ctx_.now - last_log_ > 2.0) ctx_.log(buf);
  last_log_ = ctx_.now;
  const skills::ControlCommand stop{0.0, cmd.steer};
  ++stops_;
  const bool give_up = patience_.stop(ctx_.now, period);
  if (ctx_.tracing() && patience_.newEpisode()) {
    // The return nearest the footprint: what the map may lack.
    Vec2 nearest(std::nan(""), std::nan(""));
    const double best = bodyDistance(parts_, s.pose, points_, &ctx_.safety_ignore, 1.0, &nearest);
    char line[320];
    std::snprintf(line, sizeof line,
                  "stop t=%.2f pose (%.2f, %.2f, %.2f) v %.2f steer %.2f cmd (%.2f, %.2f) clearance %.3f to (%.2f, "
                  "%.2f) node %s",
                  ctx_.now, s.pose.x, s.pose.y, s.pose.yaw, s.speed, s.steer, cmd.speed, stop.steer, best, nearest.x(),
                  nearest.y(), ctx_.active_node.c_str());
    ctx_.trace(line);
  }
  // Waiting longer helps nothing (re-planning after the stall time went into
  // the same return): the navigation fails, and the tree backs up or
  // re-plans from here.
  if (give_up && ctx_.navigator.status() == skills::Navigator::Status::kFollowing) {
    const double p = ctx_.skills.safety.stop_patience;
    std::snprintf(buf, sizeof buf, "stopped by the safety check for %.1f s of %.1f s: a return within %.0f cm ahead", p,
                  2.0 * p, 100.0 * ctx_.skills.safety.margin);
    ctx_.navigator.abort(buf);
    ctx_.log(std::string(buf) + ", in " + ctx_.active_node);
  }
  return stop;
}

}  // namespace trolleybot::nodes
