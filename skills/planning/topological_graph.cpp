#include "skills/planning/topological_graph.h"

#include "common/option_table.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <queue>
#include <unordered_set>

#include "common/errors.h"

namespace trolleybot::skills {

const OptionTable<TopologicalGraphOptions>& topologicalGraphOptionTable() {
  using O = TopologicalGraphOptions;
  static const auto t =
      OptionTable<O>()
          .number("spacing", &O::spacing, 0.05, 100.0, "m", "between candidate nodes")
          .number("clearance", &O::clearance, 0.0, 10.0, "m", "nodes and edges keep this from every obstacle")
          .number("connect_radius", &O::connect_radius, 0.05, 1000.0, "m", "nodes nearer than this are joined")
          .integer("push_iterations", &O::push_iterations, 1, 1000, "push-outs per node")
          .number("max_gap", &O::max_gap, 0.0, 1000.0, "m", "gaps up to this get a node at their middle")
          .require([](const O& o) { return o.connect_radius > o.spacing; }, "connect_radius must exceed spacing")
          .require([](const O& o) { return o.max_gap <= o.connect_radius; }, "max_gap must not exceed connect_radius");
  return t;
}

bool TopologicalGraphOptions::isValid(std::string* why) const {
  return topologicalGraphOptionTable().check(*this, why);
}

namespace {

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

bool segmentsIntersect(const Segment2& s, const Segment2& t) {
  const Vec2 r = s.b - s.a, q = t.b - t.a;
  const double d = cross(r, q);
  if (std::abs(d) < 1e-12) return false;  // parallel: the endpoint distances decide
  const double u = cross(t.a - s.a, q) / d, v = cross(t.a - s.a, r) / d;
  return u >= 0.0 && u <= 1.0 && v >= 0.0 && v <= 1.0;
}

double segmentDistance(const Segment2& s, const Segment2& t) {
  if (segmentsIntersect(s, t)) return 0.0;
  return std::min(
      {distanceToSegment(s.a, t), distanceToSegment(s.b, t), distanceToSegment(t.a, s), distanceToSegment(t.b, s)});
}

Vec2 closestOnSegment(const Vec2& p, const Segment2& s) {
  const Vec2 d = s.b - s.a;
  const double l2 = d.squaredNorm();
  const double t = l2 > 0 ? std::clamp((p - s.a).dot(d) / l2, 0.0, 1.0) : 0.0;
  return s.a + t * d;
}

}  // namespace

TopologicalGraph::TopologicalGraph(std::vector<Polygon2> obstacles, const Vec2& lo, const Vec2& hi,
                                   const TopologicalGraphOptions& options)
    : obstacles_(std::move(obstacles)), options_(options) {
  std::string why;
  if (!options_.isValid(&why)) throw InputError("topological graph options", why);
  if (!(hi.x() > lo.x() && hi.y() > lo.y()) || !lo.allFinite() || !hi.allFinite())
    throw InputError("topological graph", "the box must have a positive, finite size");
  if ((hi - lo).prod() / (options_.spacing * options_.spacing) > 4e6)
    throw InputError("topological graph", "more than 4 million candidate nodes: use a larger spacing");
  // Obstacle edges, bucketed on a grid of connect_radius cells.
  for (size_t k = 0; k < obstacles_.size(); ++k) {
    const Polygon2& poly = obstacles_[k];
    for (size_t i = 0; i < poly.size(); ++i)
      obstacle_edges_.push_back({{poly[i], poly[(i + 1) % poly.size()]}, static_cast<int>(k)});
  }
  bucket_size_ = options_.connect_radius;
  const double pad = 4.0 + options_.clearance;
  bucket_origin_ = lo - Vec2(pad, pad);
  bucket_nx_ = static_cast<int>(std::ceil((hi.x() - lo.x() + 2 * pad) / bucket_size_)) + 1;
  bucket_ny_ = static_cast<int>(std::ceil((hi.y() - lo.y() + 2 * pad) / bucket_size_)) + 1;
  buckets_.assign(static_cast<size_t>(bucket_nx_) * bucket_ny_, {});
  for (size_t e = 0; e < obstacle_edges_.size(); ++e) {
    const Segment2& s = obstacle_edges_[e].segment;
    const int x0 = bucketX(std::min(s.a.x(), s.b.x()));
    const int x1 = bucketX(std::max(s.a.x(), s.b.x()));
    const int y0 = bucketY(std::min(s.a.y(), s.b.y()));
    const int y1 = bucketY(std::max(s.a.y(), s.b.y()));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) buckets_[static_cast<size_t>(y) * bucket_nx_ + x].push_back(static_cast<int>(e));
  }
  stamp_.assign(obstacle_edges_.size(), 0);

  // Candidate nodes on the lattice, pushed out where they are not clear.
  for (double y = lo.y() + options_.spacing / 2; y < hi.y(); y += options_.spacing)
    for (double x = lo.x() + options_.spacing / 2; x < hi.x(); x += options_.spacing) {
      const Vec2 p(x, y);
      if (clearance(p) >= options_.clearance) {
        nodes_.push_back({p, false});
      } else if (auto q = pushOut(p)) {
        nodes_.push_back({*q, true});
      }
    }
  // Gap nodes: a lattice misses most doors (a 1.2 m door leaves no lattice
  // point with 0.4 m clearance on both sides of its line), so the midpoint
  // of every pair of vertices of different obstacles that are between 2·c
  // and max_gap apart is a candidate too (pushed out like the others).
  {
    std::vector<Vec2> verts;
    std::vector<int> owner;
    for (size_t k = 0; k < obstacles_.size(); ++k)
      for (const Vec2& v : obstacles_[k]) {
        verts.push_back(v);
        owner.push_back(static_cast<int>(k));
      }
    std::vector<std::vector<int>> vb(buckets_.size());
    for (size_t i = 0; i < verts.size(); ++i)
      vb[static_cast<size_t>(bucketY(verts[i].y())) * bucket_nx_ + bucketX(verts[i].x())].push_back(
          static_cast<int>(i));
    const double min_gap = 2.0 * options_.clearance, max_gap = options_.max_gap;
    const double half = options_.spacing / 2;
    constexpr int64_t kKeyStride = int64_t{1} << 32;
    std::unordered_set<int64_t> seen;
    for (size_t i = 0; i < verts.size(); ++i) {
      const int cx = bucketX(verts[i].x());
      const int cy = bucketY(verts[i].y());
      for (int y = std::max(0, cy - 1); y <= std::min(bucket_ny_ - 1, cy + 1); ++y)
        for (int x = std::max(0, cx - 1); x <= std::min(bucket_nx_ - 1, cx + 1); ++x)
          for (int j : vb[static_cast<size_t>(y) * bucket_nx_ + x]) {
            if (j <= static_cast<int>(i) || owner[j] == owner[i]) continue;
            const double d = (verts[j] - verts[i]).norm();
            if (d < min_gap || d > max_gap) continue;
            const Vec2 m = 0.5 * (verts[i] + verts[j]);
            if (m.x() < lo.x() || m.y() < lo.y() || m.x() > hi.x() || m.y() > hi.y()) continue;
            // One candidate per half-spacing cell (obstacles made of many
            // small boxes have many such pairs), and only in free space (a
            // gap, not the seam between two boxes of one wall).
            const int64_t key = static_cast<int64_t>(std::floor((m.y() - lo.y()) / half)) * kKeyStride +
                                static_cast<int64_t>(std::floor((m.x() - lo.x()) / half));
            if (!seen.insert(key).second) continue;
            const double free = clearance(m);
            if (free <= 0.0) continue;
            if (free >= options_.clearance) {
              nodes_.push_back({m, false});
            } else if (auto q = pushOut(m)) {
              nodes_.push_back({*q, true});
            }
          }
    }
  }
  // Edges between visible nodes within connect_radius (node buckets).
  edges_.assign(nodes_.size(), {});
  std::vector<std::vector<int>> node_buckets(buckets_.size());
  for (size_t i = 0; i < nodes_.size(); ++i)
    node_buckets[static_cast<size_t>(bucketY(nodes_[i].position.y())) * bucket_nx_ + bucketX(nodes_[i].position.x())]
        .push_back(static_cast<int>(i));
  const double r2 = options_.connect_radius * options_.connect_radius;
  for (size_t i = 0; i < nodes_.size(); ++i) {
    const Vec2& p = nodes_[i].position;
    const int cx = bucketX(p.x()), cy = bucketY(p.y());
    for (int y = std::max(0, cy - 1); y <= std::min(bucket_ny_ - 1, cy + 1); ++y)
      for (int x = std::max(0, cx - 1); x <= std::min(bucket_nx_ - 1, cx + 1); ++x)
        for (int j : node_buckets[static_cast<size_t>(y) * bucket_nx_ + x]) {
          if (j <= static_cast<int>(i)) continue;
          const double d2 = (nodes_[j].position - p).squaredNorm();
          if (d2 > r2 || !visible(p, nodes_[j].position)) continue;
          const double d = std::sqrt(d2);
          edges_[i].push_back({j, d});
          edges_[j].push_back({static_cast<int>(i), d});
        }
  }
}

int TopologicalGraph::bucketX(double x) const {
  return std::clamp(static_cast<int>(std::floor((x - bucket_origin_.x()) / bucket_size_)), 0, bucket_nx_ - 1);
}

int TopologicalGraph::bucketY(double y) const {
  return std::clamp(static_cast<int>(std::floor((y - bucket_origin_.y()) / bucket_size_)), 0, bucket_ny_ - 1);
}

void TopologicalGraph::edgesNear(const Vec2& lo, const Vec2& hi, std::vector<int>* out) const {
  out->clear();
  if (++stamp_now_ == std::numeric_limits<int>::max()) {
    std::fill(stamp_.begin(), stamp_.end(), 0);
    stamp_now_ = 1;
  }
  const int x0 = bucketX(lo.x()), x1 = bucketX(hi.x());
  const int y0 = bucketY(lo.y()), y1 = bucketY(hi.y());
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x)
      for (int e : buckets_[static_cast<size_t>(y) * bucket_nx_ + x])
        if (stamp_[e] != stamp_now_) {
          stamp_[e] = stamp_now_;
          out->push_back(e);
        }
}

double TopologicalGraph::clearance(const Vec2& p, double horizon) const {
  std::vector<int> near;
  edgesNear(p - Vec2(horizon, horizon), p + Vec2(horizon, horizon), &near);
  double best = horizon;
  for (int e : near) best = std::min(best, distanceToSegment(p, obstacle_edges_[e].segment));
  // Inside an obstacle (any polygon with an edge near): negative.
  std::vector<int> polys;
  for (int e : near) polys.push_back(obstacle_edges_[e].polygon);
  std::sort(polys.begin(), polys.end());
  polys.erase(std::unique(polys.begin(), polys.end()), polys.end());
  for (int k : polys)
    if (pointInPolygon(obstacles_[k], p)) return -best;
  return best;
}

bool TopologicalGraph::visible(const Vec2& a, const Vec2& b) const {
  const double c = options_.clearance;
  std::vector<int> near;
  edgesNear(a.cwiseMin(b) - Vec2(c, c), a.cwiseMax(b) + Vec2(c, c), &near);
  const Segment2 s{a, b};
  for (int e : near)
    if (segmentDistance(s, obstacle_edges_[e].segment) < c) return false;
  // No edge within c and the ends outside: the segment is outside every obstacle.
  return clearance(a) >= 0.0;
}

std::optional<Vec2> TopologicalGraph::pushOut(const Vec2& p0) const {
  const double c = options_.clearance;
  Vec2 p = p0;
  for (int it = 0; it < options_.push_iterations; ++it) {
    std::vector<int> near;
    const double h = c + options_.spacing;
    edgesNear(p - Vec2(h, h), p + Vec2(h, h), &near);
    double best = std::numeric_limits<double>::infinity();
    int best_e = -1;
    for (int e : near) {
      const double d = distanceToSegment(p, obstacle_edges_[e].segment);
      if (d < best) {
        best = d;
        best_e = e;
      }
    }
    if (best_e < 0) return p;  // nothing near: clear
    const bool inside = pointInPolygon(obstacles_[obstacle_edges_[best_e].polygon], p);
    if (!inside && best >= c - 1e-9) return p;
    // Perpendicular to the nearest edge, outwards, to the clearance (and a
    // hair beyond, so that rounding does not leave it just short).
    const Segment2& s = obstacle_edges_[best_e].segment;
    const Vec2 foot = closestOnSegment(p, s);
    Vec2 n = p - foot;
    if (n.norm() < 1e-9) {  // on the edge: its normal, pointing out of the polygon
      const Vec2 d = (s.b - s.a).normalized();
      n = Vec2(-d.y(), d.x());
      if (pointInPolygon(obstacles_[obstacle_edges_[best_e].polygon], foot + 1e-6 * n)) n = -n;
    } else {
      n.normalize();
      if (inside) n = -n;
    }
    p = foot + n * (c + 1e-6);
  }
  if (clearance(p) >= c - 1e-9) return p;
  return std::nullopt;
}

std::vector<Vec2> TopologicalGraph::route(const Vec2& start, const Vec2& goal) const {
  if (visible(start, goal)) return {start, goal};
  // Dijkstra over the nodes plus start (index n) and goal (n + 1), joined to
  // the nodes they see within twice the connection radius.
  const int n = static_cast<int>(nodes_.size());
  const double reach = 2.0 * options_.connect_radius;
  auto joins = [&](const Vec2& p) {
    std::vector<std::pair<int, double>> out;
    for (int i = 0; i < n; ++i) {
      const double d = (nodes_[i].position - p).norm();
      if (d <= reach && visible(p, nodes_[i].position)) out.push_back({i, d});
    }
    return out;
  };
  const auto from_start = joins(start);
  const auto to_goal = joins(goal);
  std::vector<double> goal_cost(n, std::numeric_limits<double>::infinity());
  for (const auto& [i, d] : to_goal) goal_cost[i] = d;
  std::vector<double> dist(n + 2, std::numeric_limits<double>::infinity());
  std::vector<int> prev(n + 2, -1);
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  dist[n] = 0.0;
  open.push({0.0, n});
  while (!open.empty()) {
    // Plain locals, not structured bindings: the lambda below captures them (C++17).
    const double d = open.top().first;
    const int u = open.top().second;
    open.pop();
    if (d > dist[u]) continue;
    if (u == n + 1) break;
    const auto& out = u == n ? from_start : edges_[u];
    auto relax = [&](int v, double w) {
      if (d + w < dist[v]) {
        dist[v] = d + w;
        prev[v] = u;
        open.push({dist[v], v});
      }
    };
    for (const auto& [v, w] : out) relax(v, w);
    if (u < n && std::isfinite(goal_cost[u])) relax(n + 1, goal_cost[u]);
  }
  if (!std::isfinite(dist[n + 1])) return {};
  std::vector<Vec2> chain;
  for (int v = n + 1; v != -1; v = prev[v]) chain.push_back(v == n ? start : v == n + 1 ? goal : nodes_[v].position);
  std::reverse(chain.begin(), chain.end());
  // Line-of-sight shortening: from each kept point, jump to the farthest one it sees.
  std::vector<Vec2> out{chain.front()};
  size_t i = 0;
  while (i + 1 < chain.size()) {
    size_t j = chain.size() - 1;
    while (j > i + 1 && !visible(chain[i], chain[j])) --j;
    out.push_back(chain[j]);
    i = j;
  }
  return out;
}

SegmentedPlan planSegmented(const HybridAStar& planner, const TopologicalGraph& graph, const Pose2& start,
                            const Pose2& goal, double direct_distance) {
  SegmentedPlan out;
  auto direct = [&] {
    out.plan = planner.plan(start, goal);
    out.segments = 1;
    return out;
  };
  // A blocked start or goal: the direct search says so at once.
  const double margin = planner.options().clearance_margin;
  if (planner.footprintClearance(start) < margin || planner.footprintClearance(goal) < margin) return direct();
  const double d = (goal.position() - start.position()).norm();
  if (d <= direct_distance && graph.visible(start.position(), goal.position())) return direct();
  const std::vector<Vec2> route = graph.route(start.position(), goal.position());
  if (route.size() <= 2) return direct();
  // Waypoint poses: heading along the route (the bisector of the legs);
  // a waypoint whose footprint is not clear at that heading is skipped.
  std::vector<Pose2> poses{start};
  for (size_t i = 1; i + 1 < route.size(); ++i) {
    const Vec2 in = (route[i] - route[i - 1]).normalized(), out_dir = (route[i + 1] - route[i]).normalized();
    const Vec2 h = in + out_dir;
    const double yaw = h.norm() > 1e-6 ? std::atan2(h.y(), h.x()) : std::atan2(out_dir.y(), out_dir.x());
    const Pose2 p{route[i].x(), route[i].y(), yaw};
    if (planner.footprintClearance(p) > 0.0) poses.push_back(p);
  }
  poses.push_back(goal);
  out.waypoints = route;
  PlanResult whole;
  whole.status = PlanResult::Status::kFound;
  for (size_t i = 0; i + 1 < poses.size(); ++i) {
    const PlanResult seg = planner.plan(poses[i], poses[i + 1]);
    ++out.segments;
    whole.expansions += seg.expansions;
    if (!seg.found()) {
      // The route's waypoint may be a poor pose for the footprint: search
      // the whole query directly instead (its result stands, whatever it is).
      const int64_t spent = whole.expansions;
      const int segments = out.segments;
      direct();
      out.plan.expansions += spent;
      out.segments += segments;
      out.fell_back_direct = true;
      return out;
    }
    const size_t skip = whole.path.empty() ? 0 : 1;  // the joint pose once
    whole.path.insert(whole.path.end(), seg.path.begin() + static_cast<std::ptrdiff_t>(skip), seg.path.end());
    whole.length += seg.length;
    whole.min_clearance = i == 0 ? seg.min_clearance : std::min(whole.min_clearance, seg.min_clearance);
  }
  out.plan = std::move(whole);
  return out;
}

}  // namespace trolleybot::skills
