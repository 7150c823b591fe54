#include "world_model/obstacle_layer.h"

// CGAL is confined to this file (slow to compile; see STYLE.md).
#include <CGAL/Boolean_set_operations_2.h>
#include <CGAL/Exact_predicates_exact_constructions_kernel.h>
#include <CGAL/Polygon_2.h>
#include <CGAL/Polygon_set_2.h>
#include <CGAL/Polygon_with_holes_2.h>
#include <CGAL/convex_hull_2.h>

#include <algorithm>
#include <cmath>
#include <iterator>
#include <list>

#include "common/errors.h"

namespace trolleybot::world_model {

namespace {

using Kernel = CGAL::Exact_predicates_exact_constructions_kernel;
using CPoint = Kernel::Point_2;
using CPolygon = CGAL::Polygon_2<Kernel>;
using CPolygonWithHoles = CGAL::Polygon_with_holes_2<Kernel>;
using CPolygonSet = CGAL::Polygon_set_2<Kernel>;

CPolygon toCgal(const Polygon2& p) {
  CPolygon out;
  for (const Vec2& v : p) out.push_back(CPoint(v.x(), v.y()));
  return out;
}

Polygon2 fromCgal(const CPolygon& p) {
  Polygon2 out;
  out.reserve(p.size());
  for (auto it = p.vertices_begin(); it != p.vertices_end(); ++it)
    out.emplace_back(CGAL::to_double(it->x()), CGAL::to_double(it->y()));
  return out;
}

double cross(const Vec2& a, const Vec2& b, const Vec2& c) {
  return (b - a).x() * (c - a).y() - (b - a).y() * (c - a).x();
}

/// Douglas–Peucker on the chain p[i..j] (indices mod n), keeping the ends.
void simplifyChain(const Polygon2& p, size_t i, size_t j, double tol, std::vector<char>* keep) {
  const size_t n = p.size();
  if ((j + n - i) % n < 2) return;
  double worst = -1.0;
  size_t at = i;
  for (size_t k = (i + 1) % n; k != j; k = (k + 1) % n) {
    const double d = distanceToSegment(p[k], {p[i], p[j]});
    if (d > worst) {
      worst = d;
      at = k;
    }
  }
  if (worst <= tol) return;
  (*keep)[at] = 1;
  simplifyChain(p, i, at, tol, keep);
  simplifyChain(p, at, j, tol, keep);
}

/// A closed ring simplified: split at vertex 0 and the vertex farthest from it.
Polygon2 simplifyRing(const Polygon2& p, double tol) {
  const size_t n = p.size();
  if (n <= 4 || tol <= 0.0) return p;
  size_t far = 0;
  double best = -1.0;
  for (size_t k = 1; k < n; ++k) {
    const double d = (p[k] - p[0]).squaredNorm();
    if (d > best) {
      best = d;
      far = k;
    }
  }
  std::vector<char> keep(n, 0);
  keep[0] = keep[far] = 1;
  simplifyChain(p, 0, far, tol, &keep);
  simplifyChain(p, far, 0, tol, &keep);
  Polygon2 out;
  for (size_t k = 0; k < n; ++k)
    if (keep[k]) out.push_back(p[k]);
  return out;
}

Vec2 lowOf(const Polygon2& p) {
  Vec2 lo = p.front();
  for (const Vec2& v : p) lo = lo.cwiseMin(v);
  return lo;
}
Vec2 highOf(const Polygon2& p) {
  Vec2 hi = p.front();
  for (const Vec2& v : p) hi = hi.cwiseMax(v);
  return hi;
}

bool boxesOverlap(const Vec2& alo, const Vec2& ahi, const Vec2& blo, const Vec2& bhi, double grow) {
  return alo.x() <= bhi.x() + grow && blo.x() <= ahi.x() + grow && alo.y() <= bhi.y() + grow &&
         blo.y() <= ahi.y() + grow;
}

double boxDistance(const Vec2& lo, const Vec2& hi, const Vec2& p) {
  const double dx = std::max({lo.x() - p.x(), 0.0, p.x() - hi.x()});
  const double dy = std::max({lo.y() - p.y(), 0.0, p.y() - hi.y()});
  return std::hypot(dx, dy);
}

double distanceTo(const MapObstacle& o, const Vec2& p) {
  if (pointInPolygon(o.polygon, p)) return 0.0;
  return distanceToPolygonBoundary(o.polygon, p);
}

}  // namespace

double MapObstacle::area() const { return std::abs(signedArea(polygon)); }

Polygon2 repairPolygon(const Polygon2& poly) {
  Polygon2 p;
  p.reserve(poly.size());
  for (const Vec2& v : poly) {
    if (!v.allFinite()) return {};
    if (!p.empty() && (v - p.back()).norm() < 1e-6) continue;
    p.push_back(v);
  }
  while (p.size() > 1 && (p.front() - p.back()).norm() < 1e-6) p.pop_back();
  // Collinear vertices (repeat until none: removing one can expose another).
  bool changed = true;
  while (changed && p.size() >= 3) {
    changed = false;
    for (size_t k = 0; k < p.size() && p.size() >= 3; ++k) {
      const Vec2& a = p[(k + p.size() - 1) % p.size()];
      const Vec2& c = p[(k + 1) % p.size()];
      const double len = (c - a).norm();
      if (std::abs(cross(a, p[k], c)) <= 1e-9 * std::max(1.0, len * len)) {
        p.erase(p.begin() + static_cast<long>(k));
        changed = true;
        break;
      }
    }
  }
  if (p.size() < 3 || std::abs(signedArea(p)) < 1e-9) return {};
  const CPolygon c = toCgal(p);
  if (!c.is_simple()) return {};
  if (signedArea(p) < 0) std::reverse(p.begin(), p.end());
  return p;
}

ObstacleLayer::ObstacleLayer(const ObstacleLayerOptions& options) : options_(options) {
  std::string why;
  if (!options_.isValid(&why)) throw InputError("world_model.obstacles", why);
}
ObstacleLayer::~ObstacleLayer() = default;
ObstacleLayer::ObstacleLayer(ObstacleLayer&&) noexcept = default;
ObstacleLayer& ObstacleLayer::operator=(ObstacleLayer&&) noexcept = default;
ObstacleLayer::ObstacleLayer(const ObstacleLayer&) = default;
ObstacleLayer& ObstacleLayer::operator=(const ObstacleLayer&) = default;

namespace {

/// A CGAL result ring back in doubles, simplified and repaired; the
/// unsimplified ring when simplifying broke it; empty when neither is valid.
/// (An outer boundary out of CGAL may be only relatively simple — a vertex
/// touching the boundary — which no boolean operation takes as a Polygon_2;
/// the repair's simplicity check on the doubles catches it, and the convex
/// hull, always simple, stands in.)
Polygon2 finish(const CPolygon& ring, double tolerance) {
  const Polygon2 raw = fromCgal(ring);
  Polygon2 p = repairPolygon(simplifyRing(raw, tolerance));
  if (p.empty()) p = repairPolygon(raw);
  if (p.empty() && raw.size() >= 3) {
    std::vector<CPoint> in, hull;
    for (const Vec2& v : raw) in.emplace_back(v.x(), v.y());
    CGAL::convex_hull_2(in.begin(), in.end(), std::back_inserter(hull));
    p = repairPolygon(fromCgal(CPolygon(hull.begin(), hull.end())));
  }
  return p;
}

/// The outer boundary of the largest piece of a polygon set (empty set: none).
bool largestOuter(const CPolygonSet& set, CPolygon* out) {
  std::list<CPolygonWithHoles> pieces;
  set.polygons_with_holes(std::back_inserter(pieces));
  double best = -1.0;
  for (const CPolygonWithHoles& p : pieces) {
    const double a = CGAL::to_double(p.outer_boundary().area());
    if (a > best) {
      best = a;
      *out = p.outer_boundary();
    }
  }
  return best > 0.0;
}

void setBox(MapObstacle* o) {
  o->lo = lowOf(o->polygon);
  o->hi = highOf(o->polygon);
  o->changed = true;
}

}  // namespace

ObstacleLayerStats ObstacleLayer::insert(const std::vector<Polygon2>& footprints, double stamp) {
  ObstacleLayerStats stats;
  const double tol = options_.merge_tolerance;
  for (const Polygon2& raw : footprints) {
    const Polygon2 f = repairPolygon(raw);
    if (f.empty() || std::abs(signedArea(f)) < options_.min_area) {
      ++stats.rejected;
      continue;
    }
    const Vec2 lo = lowOf(f), hi = highOf(f);
    std::vector<size_t> near;
    for (size_t k = 0; k < obstacles_.size(); ++k)
      if (boxesOverlap(lo, hi, obstacles_[k].lo, obstacles_[k].hi, tol)) near.push_back(k);
    // Nothing new: every vertex within the tolerance of an obstacle held.
    const bool covered = !near.empty() && std::all_of(f.begin(), f.end(), [&](const Vec2& v) {
      return std::any_of(near.begin(), near.end(), [&](size_t k) { return distanceTo(obstacles_[k], v) <= tol; });
    });
    if (covered) {
      for (size_t k : near) {
        MapObstacle& o = obstacles_[k];
        if (std::any_of(f.begin(), f.end(), [&](const Vec2& v) { return distanceTo(o, v) <= tol; })) {
          ++o.sightings;
          o.last_seen = stamp;
        }
      }
      ++stats.unchanged;
      continue;
    }
    const CPolygon own = toCgal(f);
    CPolygonSet joined(own);
    std::vector<size_t> absorbed;
    for (size_t k : near) {
      const CPolygon other = toCgal(obstacles_[k].polygon);
      if (!CGAL::do_intersect(own, other)) continue;
      joined.join(other);
      absorbed.push_back(k);
    }
    // The union's largest piece (touching only at a point leaves two).
    CPolygon outer;
    Polygon2 merged;
    if (largestOuter(joined, &outer)) merged = finish(outer, options_.simplify_tolerance);
    if (merged.empty()) {
      ++stats.rejected;
      continue;
    }
    if (absorbed.empty()) {
      MapObstacle o;
      o.id = next_id_++;
      o.polygon = std::move(merged);
      o.sightings = 1;
      o.first_seen = o.last_seen = stamp;
      setBox(&o);
      obstacles_.push_back(std::move(o));
      ++stats.added;
      continue;
    }
    // The lowest id survives with the union; the others are gone.
    MapObstacle& keep = obstacles_[absorbed.front()];
    for (size_t k : absorbed) {
      keep.sightings = std::max(keep.sightings, obstacles_[k].sightings);
      keep.first_seen = std::min(keep.first_seen, obstacles_[k].first_seen);
    }
    ++keep.sightings;
    keep.last_seen = stamp;
    keep.polygon = std::move(merged);
    setBox(&keep);
    for (size_t i = absorbed.size(); i-- > 1;) obstacles_.erase(obstacles_.begin() + static_cast<long>(absorbed[i]));
    ++stats.merged;
  }
  return stats;
}

namespace {

/// Replaces obstacle `k` by its difference with `cut`; returns the pieces
/// left (0: it vanished). New pieces beyond the first get new ids.
int cutObstacle(std::vector<MapObstacle>* obstacles, size_t k, const CPolygon& cut, const ObstacleLayerOptions& o,
                int* next_id, std::vector<MapObstacle>* extra) {
  MapObstacle& ob = (*obstacles)[k];
  std::list<CPolygonWithHoles> pieces;
  CGAL::difference(toCgal(ob.polygon), cut, std::back_inserter(pieces));
  std::vector<Polygon2> kept;
  for (const CPolygonWithHoles& piece : pieces) {
    Polygon2 p = finish(piece.outer_boundary(), o.simplify_tolerance);
    if (!p.empty() && std::abs(signedArea(p)) >= o.min_area) kept.push_back(std::move(p));
  }
  // Largest piece first: it keeps the id.
  std::sort(kept.begin(), kept.end(),
            [](const Polygon2& a, const Polygon2& b) { return std::abs(signedArea(a)) > std::abs(signedArea(b)); });
  for (size_t i = 1; i < kept.size(); ++i) {
    MapObstacle n = ob;
    n.id = (*next_id)++;
    n.polygon = std::move(kept[i]);
    setBox(&n);
    extra->push_back(std::move(n));
  }
  if (kept.empty()) return 0;
  ob.polygon = std::move(kept.front());
  setBox(&ob);
  return static_cast<int>(kept.size());
}

/// Cuts every obstacle for which `cut_for` gives a cut polygon (returns
/// true); pieces under min_area vanish, a split obstacle's pieces beyond the
/// largest get new ids (appended, so the list stays sorted by id).
ObstacleLayerStats cutEach(std::vector<MapObstacle>* obstacles, const ObstacleLayerOptions& o, int* next_id,
                           const std::function<bool(const MapObstacle&, CPolygon*)>& cut_for) {
  ObstacleLayerStats stats;
  std::vector<MapObstacle> extra;
  std::vector<char> gone(obstacles->size(), 0);
  for (size_t k = 0; k < obstacles->size(); ++k) {
    CPolygon cut;
    if (!cut_for((*obstacles)[k], &cut)) continue;
    if (cutObstacle(obstacles, k, cut, o, next_id, &extra) == 0) {
      gone[k] = 1;
      ++stats.removed;
    } else {
      ++stats.pruned;
    }
  }
  std::vector<MapObstacle> kept;
  for (size_t k = 0; k < obstacles->size(); ++k)
    if (!gone[k]) kept.push_back(std::move((*obstacles)[k]));
  for (MapObstacle& e : extra) kept.push_back(std::move(e));
  *obstacles = std::move(kept);
  return stats;
}

}  // namespace

ObstacleLayerStats ObstacleLayer::prune(const ScanFreeSpace& free) {
  ObstacleLayerStats stats;
  const int n = static_cast<int>(free.free_range.size());
  if (n < 8 || !free.sensor.allFinite()) return stats;
  const double width = 2.0 * M_PI / n;
  // Eroded by one bin each way and shortened by the margin.
  std::vector<double> r(n);
  for (int k = 0; k < n; ++k) {
    const double m = std::min({free.free_range[(k + n - 1) % n], free.free_range[k], free.free_range[(k + 1) % n]});
    r[k] = std::min(m, options_.prune_range) - options_.prune_margin;
  }
  auto binOf = [&](double a) {
    int b = static_cast<int>(std::floor((a + M_PI) / width));
    return ((b % n) + n) % n;
  };
  const double inner = options_.prune_min_range;
  auto vertex = [&](int k, double radius) {
    const double a = -M_PI + (k + 0.5) * width;
    return CPoint(free.sensor.x() + radius * std::cos(a), free.sensor.y() + radius * std::sin(a));
  };
  return cutEach(&obstacles_, options_, &next_id_, [&](const MapObstacle& ob, CPolygon* cut) {
    if (boxDistance(ob.lo, ob.hi, free.sensor) > options_.prune_range) return false;
    if (pointInPolygon(ob.polygon, free.sensor)) return false;  // the mapper clears the robot's own place
    const double dmin = std::max(distanceToPolygonBoundary(ob.polygon, free.sensor), inner);
    // The obstacle's angular span as seen from the sensor.
    const Vec2 c = (ob.lo + ob.hi) / 2.0;
    const double ac = std::atan2(c.y() - free.sensor.y(), c.x() - free.sensor.x());
    double amin = 0.0, amax = 0.0;
    for (const Vec2& v : ob.polygon) {
      const double a = wrapAngle(std::atan2(v.y() - free.sensor.y(), v.x() - free.sensor.x()) - ac);
      amin = std::min(amin, a);
      amax = std::max(amax, a);
    }
    if (amax - amin >= M_PI) return false;  // cannot happen outside a convex one; be safe
    const int b0 = binOf(ac + amin), b1 = binOf(ac + amax);
    const int count = ((b1 - b0 + n) % n) + 1;
    double reach = 0.0;
    for (int i = 0; i < count; ++i) reach = std::max(reach, r[(b0 + i) % n]);
    if (reach <= dmin) return false;  // the free space ends before the obstacle
    // The fan across the span, one vertex per bin, without the disc of
    // prune_min_range round the sensor (low things there may lie under
    // every beam): outer vertices at the free range, inner ones on the disc.
    CPolygon fan;
    if (inner <= 0.0) fan.push_back(CPoint(free.sensor.x(), free.sensor.y()));
    for (int i = 0; i < count; ++i) {
      const int b = (b0 + i) % n;
      fan.push_back(vertex(b, std::max(r[b], inner + 0.001)));
    }
    if (inner > 0.0)
      for (int i = count; i-- > 0;) fan.push_back(vertex((b0 + i) % n, inner));
    if (fan.size() < 3 || !fan.is_simple()) return false;
    if (fan.orientation() == CGAL::CLOCKWISE) fan.reverse_orientation();
    *cut = std::move(fan);
    return true;
  });
}

ObstacleLayerStats ObstacleLayer::fillPockets(const std::function<double(const Polygon2&)>& free_share,
                                              double max_free_share) {
  ObstacleLayerStats stats;
  for (MapObstacle& ob : obstacles_) {
    if (!ob.changed) continue;
    ob.changed = false;
    if (ob.polygon.size() < 4) continue;  // a triangle is its own hull
    const CPolygon poly = toCgal(ob.polygon);
    std::vector<CPoint> hull_points;
    CGAL::convex_hull_2(poly.vertices_begin(), poly.vertices_end(), std::back_inserter(hull_points));
    const CPolygon hull(hull_points.begin(), hull_points.end());
    if (CGAL::to_double(hull.area()) - std::abs(signedArea(ob.polygon)) < options_.min_area) continue;
    std::list<CPolygonWithHoles> pockets;
    CGAL::difference(hull, poly, std::back_inserter(pockets));
    CPolygonSet filled(poly);
    bool grew = false;
    for (const CPolygonWithHoles& pocket : pockets) {
      const Polygon2 p = fromCgal(pocket.outer_boundary());
      if (std::abs(signedArea(p)) < options_.min_area || free_share(p) >= max_free_share) continue;
      filled.join(pocket);
      grew = true;
    }
    CPolygon outer;
    if (!grew || !largestOuter(filled, &outer)) continue;
    Polygon2 out = finish(outer, options_.simplify_tolerance);
    if (out.empty()) continue;
    ob.polygon = std::move(out);
    setBox(&ob);
    ob.changed = false;
    ++stats.merged;
  }
  return stats;
}

ObstacleLayerStats ObstacleLayer::subtract(const Polygon2& area) {
  ObstacleLayerStats stats;
  const Polygon2 a = repairPolygon(area);
  if (a.empty()) return stats;
  const Vec2 lo = lowOf(a), hi = highOf(a);
  const CPolygon area_cut = toCgal(a);
  return cutEach(&obstacles_, options_, &next_id_, [&](const MapObstacle& ob, CPolygon* cut) {
    if (!boxesOverlap(lo, hi, ob.lo, ob.hi, 0.0) || !CGAL::do_intersect(toCgal(ob.polygon), area_cut)) return false;
    *cut = area_cut;
    return true;
  });
}

ObstacleLayerStats ObstacleLayer::forget(double seen_before, const std::function<bool(const MapObstacle&)>& gone) {
  ObstacleLayerStats stats;
  const auto end = std::remove_if(obstacles_.begin(), obstacles_.end(), [&](const MapObstacle& o) {
    const bool forget = o.last_seen < seen_before && gone(o);
    stats.removed += forget;
    return forget;
  });
  obstacles_.erase(end, obstacles_.end());
  return stats;
}

double clearanceTo(const std::vector<MapObstacle>& obstacles, const Vec2& p, double max_range) {
  double best = max_range;
  for (const MapObstacle& o : obstacles) {
    if (boxDistance(o.lo, o.hi, p) >= best) continue;
    best = std::min(best, distanceTo(o, p));
    if (best <= 0.0) return 0.0;
  }
  return best;
}

double ObstacleLayer::clearance(const Vec2& p, double max_range) const { return clearanceTo(obstacles_, p, max_range); }

double ObstacleLayer::totalArea() const {
  double a = 0.0;
  for (const MapObstacle& o : obstacles_) a += o.area();
  return a;
}

bool ObstacleLayer::restore(std::vector<MapObstacle> obstacles, int next_id) {
  for (MapObstacle& o : obstacles) {
    Polygon2 p = repairPolygon(o.polygon);
    if (p.empty() || o.id <= 0 || o.id >= next_id) return false;
    o.polygon = std::move(p);
    setBox(&o);
  }
  obstacles_ = std::move(obstacles);
  next_id_ = next_id;
  return true;
}

ScanFreeSpace scanFreeSpace(const Vec2& sensor, const std::vector<Vec2>& points, const std::vector<double>& z,
                            double band_low, double band_high, double max_range, int bins) {
  ScanFreeSpace out;
  out.sensor = sensor;
  if (bins < 1 || points.size() != z.size()) return out;
  out.free_range.assign(bins, 0.0);
  std::vector<char> hit(bins, 0), other(bins, 0);
  const double width = 2.0 * M_PI / bins;
  for (size_t i = 0; i < points.size(); ++i) {
    if (!points[i].allFinite() || !std::isfinite(z[i])) continue;
    const Vec2 d = points[i] - sensor;
    const double range = d.norm();
    if (range < 1e-6) continue;
    int b = static_cast<int>(std::floor((std::atan2(d.y(), d.x()) + M_PI) / width));
    b = ((b % bins) + bins) % bins;
    if (z[i] < band_low || z[i] > band_high) {
      other[b] = 1;
      continue;
    }
    if (!hit[b] || range < out.free_range[b]) out.free_range[b] = range;
    hit[b] = 1;
  }
  // A bin whose band-height beams returned nothing while its floor or
  // ceiling beams did: the sensor sees there, and the band is free out to
  // the LiDAR's range (a hall longer than it), so to max_range.
  for (int b = 0; b < bins; ++b)
    out.free_range[b] = hit[b] ? std::min(out.free_range[b], max_range) : other[b] ? max_range : 0.0;
  return out;
}

}  // namespace trolleybot::world_model
