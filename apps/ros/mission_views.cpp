#include "apps/ros/mission_views.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PolygonStamped.h>
#include <geometry_msgs/PoseArray.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Path.h>
#include <std_msgs/String.h>
#include <visualization_msgs/MarkerArray.h>

#include "common/text.h"

namespace trolleybot::apps::ros {

namespace {

using visualization_msgs::Marker;

std_msgs::ColorRGBA rgba(float r, float g, float b, float a = 1.0f) {
  std_msgs::ColorRGBA c;
  c.r = r;
  c.g = g;
  c.b = b;
  c.a = a;
  return c;
}

geometry_msgs::Point point(const Vec2& p, double z = 0.05) {
  geometry_msgs::Point q;
  q.x = p.x();
  q.y = p.y();
  q.z = z;
  return q;
}

geometry_msgs::Pose pose(const Pose2& p, double z = 0.0) {
  geometry_msgs::Pose q;
  q.position.x = p.x;
  q.position.y = p.y;
  q.position.z = z;
  q.orientation.z = std::sin(p.yaw / 2);
  q.orientation.w = std::cos(p.yaw / 2);
  return q;
}

const char* kindName(skills::TargetKind k) {
  switch (k) {
    case skills::TargetKind::kFrontier: return "frontier";
    case skills::TargetKind::kProposal: return "proposal";
    case skills::TargetKind::kTrolley: return "trolley";
    default: return "none";
  }
}

}  // namespace

struct MissionViews::Impl {
  ::ros::Publisher markers, grid, path, footprint, targets, status, diagnostics;
};

MissionViews::MissionViews(::ros::NodeHandle& pnh, const std::string& map_frame)
    : impl_(std::make_unique<Impl>()), frame_(map_frame) {
  impl_->markers = pnh.advertise<visualization_msgs::MarkerArray>("hybrid_map", 1, true);
  impl_->grid = pnh.advertise<nav_msgs::OccupancyGrid>("band", 1, true);
  impl_->path = pnh.advertise<nav_msgs::Path>("path", 1, true);
  impl_->footprint = pnh.advertise<geometry_msgs::PolygonStamped>("footprint", 1);
  impl_->targets = pnh.advertise<geometry_msgs::PoseArray>("targets", 1, true);
  impl_->status = pnh.advertise<std_msgs::String>("status", 5, true);
  impl_->diagnostics = pnh.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 5);
}

MissionViews::~MissionViews() = default;

void MissionViews::publishStatus(const nodes::MissionContext* ctx, const MissionStatus& st) {
  int seen = 0, collected = 0;
  std::string node;
  int frontiers = 0, proposals = 0;
  double explored = 0.0;
  if (ctx) {
    for (const auto& k : ctx->trolleys.trolleys()) {
      ++seen;
      collected += k.state == skills::KnownTrolley::State::kCollected;
    }
    node = ctx->active_node;
    frontiers = ctx->openFrontiers();
    proposals = ctx->pendingProposals();
    const OccupancyGrid2D& g = ctx->mapper.map().band;
    explored = g.count(Cell::kFree) * g.resolution * g.resolution;
  }
  std::ostringstream js;
  js << "{\"state\": " << jsonString(st.state) << ", \"hold\": " << jsonString(st.hold)
     << ", \"outcome\": " << jsonString(st.outcome) << ", \"node\": " << jsonString(node)
     << ", \"t\": " << (ctx ? ctx->now : 0.0) << ", \"x\": " << (ctx ? ctx->state.pose.x : 0.0)
     << ", \"y\": " << (ctx ? ctx->state.pose.y : 0.0) << ", \"yaw\": " << (ctx ? ctx->state.pose.yaw : 0.0)
     << ", \"trolleys_seen\": " << seen << ", \"trolleys_collected\": " << collected
     << ", \"holding\": " << (ctx && ctx->holding() ? "true" : "false") << ", \"frontiers\": " << frontiers
     << ", \"proposals\": " << proposals << ", \"explored_m2\": " << explored << ", \"overruns\": " << st.overruns
     << ", \"periods\": " << st.periods << ", \"dropped\": " << st.dropped << ", \"jumps\": " << st.jumps
     << ", \"holds\": " << st.holds << "}";
  std_msgs::String m;
  m.data = js.str();
  impl_->status.publish(m);
}

void MissionViews::publish(const nodes::MissionContext& ctx, const MissionStatus& st, double now, bool force) {
  const ::ros::Time stamp = ::ros::Time(std::max(0.0, now));
  const world_model::HybridMap& map = ctx.mapper.map();
  if (force || now >= next_map_) {
    next_map_ = now + 1.0;
    visualization_msgs::MarkerArray arr;
    Marker clear;
    clear.action = Marker::DELETEALL;
    arr.markers.push_back(clear);
    int id = 0;
    auto base = [&](const char* ns, int type) {
      Marker m;
      m.header.frame_id = frame_;
      m.header.stamp = stamp;
      m.ns = ns;
      m.id = id++;
      m.type = type;
      m.action = Marker::ADD;
      m.pose.orientation.w = 1.0;
      m.scale.x = m.scale.y = m.scale.z = 0.05;
      return m;
    };
    for (const world_model::MapRoom& r : map.rooms) {
      Marker m = base("rooms", Marker::LINE_STRIP);
      m.color = r.corridor ? rgba(0.95f, 0.8f, 0.1f) : rgba(0.2f, 0.5f + 0.1f * (r.id % 4), 0.9f);
      for (const Vec2& p : r.polygon) m.points.push_back(point(p));
      if (!r.polygon.empty()) m.points.push_back(point(r.polygon.front()));
      arr.markers.push_back(m);
      Marker t = base("room_ids", Marker::TEXT_VIEW_FACING);
      t.pose.position = point(r.centroid, 0.5);
      t.scale.z = 0.5;
      t.color = m.color;
      t.text = std::to_string(r.id) + (r.corridor ? " corridor" : " room") + (r.complete ? "" : " ?");
      arr.markers.push_back(t);
    }
    {
      Marker m = base("walls", Marker::LINE_LIST);
      m.scale.x = 0.08;
      m.color = rgba(0.1f, 0.1f, 0.1f);
      for (const world_model::WallSegment& w : map.wall_segments) {
        m.points.push_back(point(w.a, 0.1));
        m.points.push_back(point(w.b, 0.1));
      }
      if (!m.points.empty()) arr.markers.push_back(m);
    }
    {
      Marker m = base("obstacles", Marker::LINE_LIST);
      m.color = rgba(0.6f, 0.3f, 0.1f);
      for (const world_model::MapObstacle& o : map.obstacle_layer)
        for (size_t i = 0; i < o.polygon.size(); ++i) {
          m.points.push_back(point(o.polygon[i]));
          m.points.push_back(point(o.polygon[(i + 1) % o.polygon.size()]));
        }
      if (!m.points.empty()) arr.markers.push_back(m);
    }
    for (const world_model::TrackedProposal& p : map.proposals) {
      Marker m = base("proposals", Marker::CYLINDER);
      m.pose.position = point(p.centroid, 0.5);
      m.scale.x = m.scale.y = 0.6;
      m.scale.z = 1.0;
      switch (p.state) {
        case world_model::ProposalState::kNew: m.color = rgba(1.0f, 0.55f, 0.0f, 0.8f); break;
        case world_model::ProposalState::kTrolley: m.color = rgba(0.1f, 0.8f, 0.2f, 0.8f); break;
        case world_model::ProposalState::kRejected: m.color = rgba(0.5f, 0.5f, 0.5f, 0.5f); break;
        case world_model::ProposalState::kInspected: m.color = rgba(0.3f, 0.3f, 1.0f, 0.6f); break;
      }
      arr.markers.push_back(m);
    }
    {
      Marker m = base("frontiers", Marker::POINTS);
      m.scale.x = m.scale.y = 0.1;
      m.color = rgba(0.9f, 0.1f, 0.1f);
      for (const world_model::Frontier& f : map.frontiers)
        for (const Vec2& c : f.cells) m.points.push_back(point(c));
      if (!m.points.empty()) arr.markers.push_back(m);
    }
    {
      Marker m = base("tour", Marker::LINE_STRIP);
      m.color = rgba(0.6f, 0.1f, 0.8f);
      m.points.push_back(point(ctx.state.pose.position(), 0.3));
      for (const skills::Target& t : ctx.last_tour) {
        m.points.push_back(point(t.point, 0.3));
        Marker k = base("tour_kinds", Marker::TEXT_VIEW_FACING);
        k.pose.position = point(t.point, 0.8);
        k.scale.z = 0.3;
        k.color = m.color;
        k.text = std::string(kindName(t.kind)) + " T" + std::to_string(t.group);
        arr.markers.push_back(k);
      }
      if (m.points.size() > 1) arr.markers.push_back(m);
    }
    impl_->markers.publish(arr);

    nav_msgs::OccupancyGrid g;
    g.header.frame_id = frame_;
    g.header.stamp = stamp;
    const OccupancyGrid2D& band = map.band;
    g.info.resolution = static_cast<float>(band.resolution);
    g.info.width = band.width;
    g.info.height = band.height;
    g.info.origin.position.x = band.origin.x();
    g.info.origin.position.y = band.origin.y();
    g.info.origin.orientation.w = 1.0;
    g.data.resize(band.cells.size());
    for (size_t i = 0; i < band.cells.size(); ++i)
      g.data[i] = band.cells[i] == Cell::kUnknown ? -1 : band.cells[i] == Cell::kFree ? 0 : 100;
    impl_->grid.publish(g);

    diagnostic_msgs::DiagnosticArray d;
    d.header.stamp = stamp;
    diagnostic_msgs::DiagnosticStatus s;
    s.name = "trolleybot: mission";
    s.hardware_id = "trolleybot";
    s.level = !st.hold.empty() || st.overruns * 100 > st.periods + 100 ? diagnostic_msgs::DiagnosticStatus::WARN
                                                                       : diagnostic_msgs::DiagnosticStatus::OK;
    s.message = st.state + (st.hold.empty() ? "" : ": " + st.hold);
    auto kv = [&](const std::string& k, const std::string& v) {
      diagnostic_msgs::KeyValue x;
      x.key = k;
      x.value = v;
      s.values.push_back(x);
    };
    kv("control periods", std::to_string(st.periods));
    kv("overruns", std::to_string(st.overruns));
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.1f", st.period_p99_ms);
    kv("period p99 [ms]", buf);
    kv("clouds", std::to_string(st.clouds));
    kv("scans mapped", std::to_string(map.scans));
    kv("messages dropped", std::to_string(st.dropped));
    kv("holds", std::to_string(st.holds));
    kv("odometry jumps", std::to_string(st.jumps));
    d.status.push_back(s);
    impl_->diagnostics.publish(d);
  }
  if (force || now >= next_fast_) {
    next_fast_ = now + 0.2;
    nav_msgs::Path path;
    path.header.frame_id = frame_;
    path.header.stamp = stamp;
    for (const skills::PathPose& p : ctx.navigator.path()) {
      geometry_msgs::PoseStamped ps;
      ps.header = path.header;
      ps.pose = pose(p.pose);
      path.poses.push_back(ps);
    }
    impl_->path.publish(path);
    geometry_msgs::PolygonStamped fp;
    fp.header = path.header;
    for (const Vec2& c : ctx.model.base.footprint()) {
      const Vec2 w = ctx.state.pose.transform(c);
      geometry_msgs::Point32 q;
      q.x = static_cast<float>(w.x());
      q.y = static_cast<float>(w.y());
      fp.polygon.points.push_back(q);
    }
    impl_->footprint.publish(fp);
    geometry_msgs::PoseArray targets;
    targets.header = path.header;
    for (const skills::Target& t : ctx.last_tour) targets.poses.push_back(pose(t.goal));
    impl_->targets.publish(targets);
    publishStatus(&ctx, st);
  }
}

}  // namespace trolleybot::apps::ros
