#include "nodes/safety_guard.h"

#include <cmath>
#include <cstdio>

#include "world_model/cloud_segmenter.h"

namespace trolleybot::nodes {

SafetyGuard::SafetyGuard(MissionContext& context) : ctx_(context), patience_(context.skills.safety.stop_patience) {}

void SafetyGuard::takeScan(const Scan& raw) {
  prepare(raw);
  scan_ = raw;
}

void SafetyGuard::prepare(const Scan& raw) {
  holding_ = ctx_.holding();
  Scan scan = raw;
  const world_model::MapperOptions& mo = ctx_.mapper.options().mapper;
  world_model::maskSelf(&scan, ctx_.model, holding_, mo.self_mask_margin, mo.body_mask_margin);
  points_.clear();
  const world_model::ScanToMap to_map(scan);
  const double top = ctx_.model.base.body_height;
  // Within 3 m (what one period and a stop can reach), above the floor's
  // 8 cm and below the body's top.
  for (size_t i = 0; i < scan.points.size(); ++i) {
    if (!(scan.range[i] > 0.0f) || scan.range[i] > 3.0f) continue;
    const Eigen::Vector3d m = to_map(scan.points[i]);
    if (m.z() < 0.08 || m.z() > top) continue;
    points_.push_back(m.head<2>());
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
  const skills::VehicleGeometry geometry = skills::vehicleGeometryOf(ctx_.model, ctx_.holding());
  if (!commandUnsafe(ctx_.model.base, geometry, in, cmd)) return cmd;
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
    const Polygon2 footprint = transformPolygon(s.pose, geometry.footprint());
    // The return nearest the footprint: what the map may lack.
    Vec2 nearest(std::nan(""), std::nan(""));
    const double best = footprintDistance(footprint, points_, &ctx_.safety_ignore, 1.0, &nearest);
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
