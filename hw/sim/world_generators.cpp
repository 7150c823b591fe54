// Seeded procedural worlds (office, terminal) and the placement of start, dock
// and trolleys that every generated or imported world shares.

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

#include "common/errors.h"
#include "hw/sim/floor_grid.h"
#include "hw/sim/reachability.h"
#include "hw/sim/rng.h"
#include "hw/sim/trolley_model.h"
#include "hw/sim/world_io.h"

namespace trolleybot::hw::sim {

namespace {

constexpr double kWallThickness = 0.15;

/// A straight wall from a to b with door gaps given as (centre offset along
/// the wall from a, width). Above each gap a lintel closes the wall from
/// `door_height` to the ceiling, as in real buildings: the wall stays
/// continuous for the LiDAR layers near the ceiling (paper Eq. 2-3).
void addWall(World& w, const Vec2& a, const Vec2& b, std::vector<std::pair<double, double>> doors = {},
             double door_height = 2.1) {
  const double len = (b - a).norm();
  const Vec2 dir = (b - a) / len;
  std::sort(doors.begin(), doors.end());
  double s = 0.0;
  for (const auto& [c, width] : doors) {
    const double e = c - width / 2;
    if (e - s > 0.05) w.solids.push_back(Prism::wall(a + s * dir, a + e * dir, kWallThickness));
    Prism lintel = Prism::wall(a + e * dir, a + (c + width / 2) * dir, kWallThickness);
    lintel.half_extent.x() -= kWallThickness / 2;  // spans the gap only
    lintel.z_min = door_height;
    w.solids.push_back(lintel);
    w.doors.push_back({a + e * dir, a + (c + width / 2) * dir, kWallThickness, door_height});
    s = c + width / 2;
  }
  if (len - s > 0.05) w.solids.push_back(Prism::wall(a + s * dir, a + len * dir, kWallThickness));
}

/// Splits [lo, hi] into pieces of width in [min_w, max_w].
std::vector<double> splitSpan(Rng& rng, double lo, double hi, double min_w, double max_w) {
  std::vector<double> cuts{lo};
  double x = lo;
  while (hi - x > max_w) {
    double next = x + rng.uniform(min_w, max_w);
    if (hi - next < min_w) next = hi - min_w;
    cuts.push_back(next);
    x = next;
  }
  cuts.push_back(hi);
  return cuts;
}

/// Distance from a convex footprint to the nearest floor solid (0 when touching).
double clearanceTo(const World& w, const Polygon2& fp, double limit, bool ignore_walls = false) {
  double best = limit;
  Vec2 lo = fp[0], hi = fp[0];
  for (const auto& v : fp) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  for (const auto& s : w.solids) {
    if (!s.touchesFloor() || (ignore_walls && s.label == PointClass::kWall)) continue;
    const double r = s.boundingRadius();
    if (s.center.x() + r < lo.x() - limit || s.center.x() - r > hi.x() + limit || s.center.y() + r < lo.y() - limit ||
        s.center.y() - r > hi.y() + limit)
      continue;
    const Polygon2 other = s.footprint();
    if (convexPolygonsOverlap(fp, other)) return 0.0;
    for (const auto& v : fp) best = std::min(best, distanceToPolygonBoundary(other, v));
    for (const auto& v : other) best = std::min(best, distanceToPolygonBoundary(fp, v));
  }
  return best;
}

/// Rejection-samples furniture into the axis-aligned room [lo, hi]; each piece
/// keeps `clearance` from every other solid unless it stands against a wall.
void furnishRoom(World& w, Rng& rng, const Vec2& lo, const Vec2& hi, int pieces, const std::vector<Vec2>& keep_clear) {
  for (int k = 0; k < pieces; ++k) {
    for (int attempt = 0; attempt < 40; ++attempt) {
      const double kind = rng.uniform();
      Prism p;
      bool against_wall = false;
      if (kind < 0.45) {  // desk or table
        p = Prism::box({0, 0}, {rng.uniform(1.2, 1.8), rng.uniform(0.6, 0.9)}, rng.bernoulli(0.5) ? 0.0 : M_PI / 2, 0.0,
                       0.75, PointClass::kObstacle);
      } else if (kind < 0.7) {  // tall cabinet or shelf against a wall
        p = Prism::box({0, 0}, {rng.uniform(0.8, 1.6), rng.uniform(0.4, 0.5)}, 0.0, 0.0, rng.uniform(1.8, 2.2),
                       PointClass::kObstacle);
        against_wall = true;
      } else if (kind < 0.85) {  // round table
        p = Prism::cylinder({0, 0}, rng.uniform(0.4, 0.6), 0.0, 0.75, PointClass::kObstacle);
      } else {  // bench
        p = Prism::box({0, 0}, {rng.uniform(1.5, 2.5), 0.5}, rng.bernoulli(0.5) ? 0.0 : M_PI / 2, 0.0, 0.45,
                       PointClass::kObstacle);
      }
      if (against_wall) {
        const int side = rng.uniformInt(0, 3);
        const double gap = kWallThickness / 2;  // flush: no unreachable slit behind it
        const double hy = p.half_extent.y(), hx = p.half_extent.x();
        if (side < 2) {
          p.yaw = 0.0;
          p.center = {rng.uniform(lo.x() + hx + 0.2, hi.x() - hx - 0.2),
                      side == 0 ? lo.y() + gap + hy : hi.y() - gap - hy};
        } else {
          p.yaw = M_PI / 2;
          p.center = {side == 2 ? lo.x() + gap + hy : hi.x() - gap - hy,
                      rng.uniform(lo.y() + hx + 0.2, hi.y() - hx - 0.2)};
        }
      } else {
        const double r = p.boundingRadius();
        if (hi.x() - lo.x() < 2 * r + 2.0 || hi.y() - lo.y() < 2 * r + 2.0) continue;
        p.center = {rng.uniform(lo.x() + r + 1.0, hi.x() - r - 1.0), rng.uniform(lo.y() + r + 1.0, hi.y() - r - 1.0)};
      }
      const Polygon2 fp = p.footprint();
      bool blocked = false;
      for (const auto& c : keep_clear)
        if (convexPolygonIntersectsDisc(fp, c, 1.6)) blocked = true;
      if (blocked) continue;
      // Free-standing pieces keep a robot-wide lane all around; wall pieces only
      // need to stay off the other furniture.
      if (clearanceTo(w, fp, 1.1, /*ignore_walls=*/against_wall) < 1.1) continue;
      w.solids.push_back(p);
      break;
    }
  }
}

}  // namespace

World generateOffice(const GeneratorOptions& options) {
  Rng rng(Rng::mix(options.seed, 0x0ff1ce));
  World w;
  w.name = "office";
  std::ostringstream src;
  src << "gen:office?seed=" << options.seed << "&trolleys=" << options.trolleys;
  w.source = src.str();
  const double W = 20.0, H = 20.0;
  w.default_ceiling = 3.0;
  addWall(w, {0, 0}, {W, 0});
  addWall(w, {W, 0}, {W, H});
  addWall(w, {W, H}, {0, H});
  addWall(w, {0, H}, {0, 0});
  const double cy = 10.0 + rng.uniform(-1.5, 1.5);
  const double half = 1.3;  // corridor half-width
  // A lowered ceiling over the corridor: the office has two ceiling heights.
  w.ceiling_regions.push_back({rectanglePolygon({0, cy - half}, {W, cy + half}), 2.6});
  std::vector<Vec2> doors;
  std::vector<Polygon2> rooms;
  for (int side = 0; side < 2; ++side) {
    const double wall_y = side == 0 ? cy - half : cy + half;
    const double far_y = side == 0 ? 0.0 : H;
    const auto cuts = splitSpan(rng, 0.0, W, 4.0, 7.0);
    std::vector<std::pair<double, double>> gaps;
    for (size_t i = 0; i + 1 < cuts.size(); ++i) {
      const double x0 = cuts[i], x1 = cuts[i + 1];
      const double door_w = rng.uniform(1.1, 1.4);
      const double dx = rng.uniform(x0 + 0.3 + door_w / 2, x1 - 0.3 - door_w / 2);
      gaps.push_back({dx, door_w});
      doors.push_back({dx, wall_y});
      if (i + 1 < cuts.size() - 1) {
        // Partition between neighbouring rooms; sometimes with a connecting door.
        std::vector<std::pair<double, double>> pgaps;
        const double len = std::abs(far_y - wall_y);
        if (rng.bernoulli(0.3)) {
          const double c = rng.uniform(1.0, len - 1.0);
          pgaps.push_back({c, 1.1});
          doors.push_back({x1, std::min(wall_y, far_y) + c});
        }
        addWall(w, {x1, std::min(wall_y, far_y)}, {x1, std::max(wall_y, far_y)}, pgaps);
      }
    }
    addWall(w, {0, wall_y}, {W, wall_y}, gaps);
    for (size_t i = 0; i + 1 < cuts.size(); ++i) {
      const Vec2 lo(cuts[i] + kWallThickness / 2, std::min(wall_y, far_y) + kWallThickness / 2);
      const Vec2 hi(cuts[i + 1] - kWallThickness / 2, std::max(wall_y, far_y) - kWallThickness / 2);
      rooms.push_back(rectanglePolygon(lo, hi));
      // Large rooms get a structural pillar.
      if ((hi - lo).prod() > 30.0 && rng.bernoulli(0.7)) {
        const Vec2 c = 0.5 * (lo + hi) + Vec2(rng.uniform(-0.5, 0.5), rng.uniform(-0.5, 0.5));
        w.solids.push_back(Prism::cylinder(c, 0.25, 0.0, kToCeiling, PointClass::kPillar));
      }
      furnishRoom(w, rng, lo, hi, rng.uniformInt(2, 4), doors);
    }
  }
  // Ground truth: the side rooms, and the corridor between them.
  for (const auto& r : rooms) w.rooms.push_back({r, GroundTruthRoom::Kind::kRoom});
  w.rooms.push_back({rectanglePolygon({kWallThickness / 2, cy - half + kWallThickness / 2},
                                      {W - kWallThickness / 2, cy + half - kWallThickness / 2}),
                     GroundTruthRoom::Kind::kCorridor});
  w.start = {2.0, cy, 0.0};
  w.dock = {{0.9, cy + 0.0, M_PI}, 0.8};
  w.fitBounds(0.3);
  placeTrolleys(w, options.trolleys, Rng::mix(options.seed, 0x7a11), BaseOptions{}, rooms);
  return w;
}

World generateTerminal(const GeneratorOptions& options) {
  Rng rng(Rng::mix(options.seed, 0x7e3a1));
  World w;
  w.name = "terminal";
  std::ostringstream src;
  src << "gen:terminal?seed=" << options.seed << "&trolleys=" << options.trolleys;
  w.source = src.str();
  const double L = 100.0, H = 40.0;
  const double room_y = 8.0, corridor_y = 12.0;
  w.default_ceiling = 3.0;
  // The halls are double height; side rooms and the corridor have 3 m ceilings.
  w.ceiling_regions.push_back({rectanglePolygon({0, corridor_y}, {L, H}), 5.0});
  addWall(w, {0, 0}, {L, 0});
  addWall(w, {L, 0}, {L, H});
  addWall(w, {L, H}, {0, H});
  addWall(w, {0, H}, {0, 0});
  std::vector<Vec2> doors;
  // Side rooms off the corridor.
  const auto cuts = splitSpan(rng, 0.0, L, 8.0, 14.0);
  std::vector<std::pair<double, double>> room_doors;
  for (size_t i = 0; i + 1 < cuts.size(); ++i) {
    const double door_w = rng.uniform(1.4, 2.0);
    const double dx = rng.uniform(cuts[i] + 1.0 + door_w / 2, cuts[i + 1] - 1.0 - door_w / 2);
    room_doors.push_back({dx, door_w});
    doors.push_back({dx, room_y});
    if (i + 1 < cuts.size() - 1) addWall(w, {cuts[i + 1], 0.0}, {cuts[i + 1], room_y});
  }
  addWall(w, {0, room_y}, {L, room_y}, room_doors);
  // Corridor to hall: wide openings every ~20 m.
  std::vector<std::pair<double, double>> openings;
  for (double x = 10.0 + rng.uniform(-2.0, 2.0); x < L - 5.0; x += rng.uniform(16.0, 22.0)) {
    openings.push_back({x, 3.0});
    doors.push_back({x, corridor_y});
  }
  addWall(w, {0, corridor_y}, {L, corridor_y}, openings, 2.6);
  // Two halls divided by a wall with two wide passages.
  const double split_x = 50.0 + rng.uniform(-3.0, 3.0);
  const double p1 = rng.uniform(5.0, 10.0), p2 = rng.uniform(17.0, 24.0);
  addWall(w, {split_x, corridor_y}, {split_x, H}, {{p1, 5.0}, {p2, 5.0}}, 3.5);
  doors.push_back({split_x, corridor_y + p1});
  doors.push_back({split_x, corridor_y + p2});
  // Check-in islands: two rows in each hall.
  for (double row_y : {22.0, 31.0}) {
    for (int hall = 0; hall < 2; ++hall) {
      const double x0 = hall == 0 ? 6.0 : split_x + 5.0;
      const double x1 = hall == 0 ? split_x - 5.0 : L - 6.0;
      for (double x = x0 + rng.uniform(0.0, 2.0); x < x1 - 6.0;) {
        const double len = rng.uniform(7.0, 11.0);
        if (x + len > x1) break;
        w.solids.push_back(Prism::box({x + len / 2, row_y + rng.uniform(-0.5, 0.5)}, {len, 2.0}, 0.0, 0.0, 1.1,
                                      PointClass::kObstacle));
        x += len + rng.uniform(3.5, 5.0);
      }
    }
  }
  // Pillar grid to the (high) ceiling, kept off islands and passages.
  for (double x = 8.0; x < L - 4.0; x += 12.0) {
    for (double y : {17.0, 26.5, 36.0}) {
      const Vec2 c(x + rng.uniform(-0.5, 0.5), y + rng.uniform(-0.3, 0.3));
      const Prism p = Prism::cylinder(c, 0.4, 0.0, kToCeiling, PointClass::kPillar);
      bool near_door = false;
      for (const auto& d : doors) near_door |= (d - c).norm() < 3.0;
      if (near_door || std::abs(c.x() - split_x) < 1.5 || clearanceTo(w, p.footprint(), 1.2) < 1.2) continue;
      w.solids.push_back(p);
    }
  }
  w.start = {4.0, 15.0, 0.0};
  w.dock = {{2.0, 15.0, M_PI}, 1.0};
  doors.push_back(w.start.position());
  doors.push_back(w.dock.pose.position());
  // Benches and kiosks in the halls, off the passages and the start area.
  for (int k = 0; k < 14; ++k) {
    for (int attempt = 0; attempt < 30; ++attempt) {
      const bool kiosk = rng.bernoulli(0.3);
      const Prism p = kiosk
                          ? Prism::box({rng.uniform(3.0, L - 3.0), rng.uniform(corridor_y + 2.0, H - 2.0)}, {1.2, 1.2},
                                       0.0, 0.0, 2.0, PointClass::kObstacle)
                          : Prism::box({rng.uniform(3.0, L - 3.0), rng.uniform(corridor_y + 2.0, H - 2.0)}, {3.0, 0.6},
                                       rng.bernoulli(0.5) ? 0.0 : M_PI / 2, 0.0, 0.45, PointClass::kObstacle);
      bool near_door = false;
      for (const auto& d : doors) near_door |= convexPolygonIntersectsDisc(p.footprint(), d, 2.5);
      if (near_door || clearanceTo(w, p.footprint(), 1.3) < 1.3) continue;
      w.solids.push_back(p);
      break;
    }
  }
  // Side rooms: offices, shops and storage.
  std::vector<Polygon2> rooms;
  for (size_t i = 0; i + 1 < cuts.size(); ++i) {
    const Vec2 lo(cuts[i] + kWallThickness / 2, kWallThickness / 2);
    const Vec2 hi(cuts[i + 1] - kWallThickness / 2, room_y - kWallThickness / 2);
    rooms.push_back(rectanglePolygon(lo, hi));
    furnishRoom(w, rng, lo, hi, rng.uniformInt(2, 5), doors);
  }
  // Ground truth: the side rooms, the corridor, and the two halls.
  for (const auto& r : rooms) w.rooms.push_back({r, GroundTruthRoom::Kind::kRoom});
  const double t = kWallThickness / 2;
  w.rooms.push_back({rectanglePolygon({t, room_y + t}, {L - t, corridor_y - t}), GroundTruthRoom::Kind::kCorridor});
  w.rooms.push_back({rectanglePolygon({t, corridor_y + t}, {split_x - t, H - t}), GroundTruthRoom::Kind::kRoom});
  w.rooms.push_back({rectanglePolygon({split_x + t, corridor_y + t}, {L - t, H - t}), GroundTruthRoom::Kind::kRoom});
  w.fitBounds(0.3);
  placeTrolleys(w, options.trolleys, Rng::mix(options.seed, 0x7a11), BaseOptions{}, rooms);
  return w;
}

void placeStartAndDock(World& w, const BaseOptions& base) {
  w.fitBounds(0.3);
  // 5 cm cells: at 10 cm a chair leg (a floor plan's two-pixel dot) can fall
  // between cell centres and the gaps between legs look wide open.
  FloorGrid grid(w, 0.05, false);
  // What the robot's body hits is not floor for it either (a table top at
  // 1 m over free floor, in the SDF house).
  for (const auto& s : w.solids)
    if (!s.touchesFloor() && s.z_min < base.body_height) grid.occupy(s.footprint());
  std::vector<int> sizes;
  const std::vector<int> label = grid.components(&sizes);
  if (sizes.empty()) throw InputError(w.source, "the world has no free floor");
  // The largest region inside the building: floor connected to the edge of
  // the raster is outside (a floor plan's white surroundings), unless there
  // is no other.
  std::vector<uint8_t> at_edge(sizes.size(), 0);
  for (int x = 0; x < grid.nx(); ++x)
    for (int y : {0, grid.ny() - 1})
      if (const int l = label[static_cast<size_t>(y) * grid.nx() + x]; l >= 0) at_edge[l] = 1;
  for (int y = 0; y < grid.ny(); ++y)
    for (int x : {0, grid.nx() - 1})
      if (const int l = label[static_cast<size_t>(y) * grid.nx() + x]; l >= 0) at_edge[l] = 1;
  // Candidate regions in order: enclosed ones of at least a quarter of the
  // largest region's size (largest first), then every region by size.
  std::vector<int> order(sizes.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = static_cast<int>(k);
  const int biggest = *std::max_element(sizes.begin(), sizes.end());
  auto preferred = [&](int k) { return !at_edge[k] && 4 * sizes[k] >= biggest; };
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    if (preferred(a) != preferred(b)) return preferred(a);
    return sizes[a] > sizes[b];
  });
  // Room to turn and for the dock beside the start; in tight buildings, less
  // (down to the footprint's own reach plus a margin).
  const double roomy = std::hypot(base.front_overhang + 1.5, base.width / 2);
  const double tight = std::hypot(std::max(base.front_overhang, base.rear_overhang), base.width / 2) + 0.2;
  // Within a region, the largest part the robot drives through with room to
  // spare (0.2 m a side, twice a planner's margin): free floor can be a maze
  // of gaps between chair legs (the ipa plans' meeting tables are rings of
  // chairs around open floor), and a start inside such a ring would see the
  // building but never leave it.
  const std::vector<uint8_t> roomy_floor = grid.clearanceMask(base.width / 2 + 0.2);
  int best = -1;
  for (size_t o = 0; o < order.size() && best < 0 && sizes[order[o]] * 0.0025 >= 1.0; ++o) {
    const int largest = order[o];
    std::vector<uint8_t> drive(label.size());
    for (size_t i = 0; i < label.size(); ++i) drive[i] = roomy_floor[i] && label[i] == largest;
    const std::vector<uint8_t> region = grid.largestComponent(drive);
    double best_clear = -1.0;
    for (double need = roomy; best < 0 && need >= tight - 1e-9;
         need = need > tight ? std::max(tight, need - 0.3) : 0.0) {
      const auto mask = grid.clearanceMask(need);
      for (size_t i = 0; i < mask.size(); ++i) {
        if (!mask[i] || !region[i]) continue;
        // Prefer cells that stay free with even more clearance; sampled coarsely.
        const Vec2 c = grid.cellCenter(static_cast<int>(i));
        double clear = need;
        for (double r = need + 0.25; r < need + 3.0; r += 0.25) {
          bool ok = true;
          for (int k = 0; k < 8 && ok; ++k) {
            const double ang = k * M_PI / 4;
            ok = grid.isFree(grid.cellIndex(c + r * Vec2(std::cos(ang), std::sin(ang))));
          }
          if (!ok) break;
          clear = r;
        }
        if (clear > best_clear) {
          best_clear = clear;
          best = static_cast<int>(i);
        }
      }
    }
  }
  if (best < 0) throw InputError(w.source, "no free spot large enough for the robot and the dock");
  const Vec2 c = grid.cellCenter(best);
  // The dock 1.5 m behind the start, on the side with the most room (behind
  // the +x heading first); the start faces away from it.
  auto room_at = [&](const Vec2& p) {
    double r = 0.0;
    for (; r < 2.0; r += 0.1)
      for (int k = 0; k < 16; ++k) {
        const double ang = k * M_PI / 8;
        if (!grid.isFree(grid.cellIndex(p + r * Vec2(std::cos(ang), std::sin(ang))))) return r;
      }
    return r;
  };
  double dock_dir = M_PI, dock_room = -1.0;
  for (int k = 0; k < 8; ++k) {
    const double ang = M_PI + k * M_PI / 4;
    const double room = room_at(c + 1.5 * Vec2(std::cos(ang), std::sin(ang)));
    if (room > dock_room + 1e-9) {
      dock_room = room;
      dock_dir = ang;
    }
  }
  const Vec2 d = c + 1.5 * Vec2(std::cos(dock_dir), std::sin(dock_dir));
  w.start = {c.x(), c.y(), wrapAngle(dock_dir + M_PI)};
  w.dock = {{d.x(), d.y(), wrapAngle(dock_dir)}, 0.8};
}

namespace {

/// Where the car-like base can take a trolley from (CarReachability): its
/// approach pose 1 m behind the grasp pose reached from the start, and the
/// grasp pose reached holding the trolley from a pose that puts the load on
/// the dock (any of eight headings, as ReturnToDock tries them).
class FetchReachability {
 public:
  FetchReachability(const FloorGrid& grid, const World& w, const BaseOptions& base)
      : world_(w),
        base_(base),
        bare_(grid, bodyRectangle(base), turningRadius(base), {w.start}),
        held_(grid,
              {base.rear_overhang, base.front_overhang + TrolleyModel::kHandleBehind + TrolleyModel::kLength,
               std::max(base.width, TrolleyModel::kWidth)},
              turningRadius(base), dockPoses(w, base)) {}

  bool canFetch(const Pose2& handle) const {
    const Vec2 axis(std::cos(handle.yaw), std::sin(handle.yaw));
    const Vec2 grasp = handle.position() - base_.front_overhang * axis;
    const Vec2 approach = grasp - 1.0 * axis;
    constexpr double kTolerance = 0.35;  // [rad] about one heading bin either way
    return bare_.reached({approach.x(), approach.y(), handle.yaw}, kTolerance) &&
           held_.reached({grasp.x(), grasp.y(), handle.yaw}, kTolerance);
  }

  static std::vector<Pose2> dockPoses(const World& w, const BaseOptions& base) {
    // The load's centre (the handle half a frame and the handle's offset
    // ahead of the bumper) on the dock.
    const double reach = base.front_overhang + TrolleyModel::kHandleBehind + 0.5 * TrolleyModel::kLength;
    std::vector<Pose2> poses;
    for (int j = 0; j < 8; ++j) {
      const double yaw = wrapAngle(w.dock.pose.yaw + j * M_PI / 4);
      poses.push_back({w.dock.pose.x - reach * std::cos(yaw), w.dock.pose.y - reach * std::sin(yaw), yaw});
    }
    return poses;
  }

  /// Whether the base reaches, from the start, a pose that puts the load on the dock.
  bool dockReached() const {
    for (const Pose2& p : dockPoses(world_, base_))
      if (bare_.reached(p, 0.35)) return true;
    return false;
  }

 private:
  World world_;
  BaseOptions base_;
  CarReachability bare_;
  CarReachability held_;
};

}  // namespace

Fetchability fetchability(const World& w, const BaseOptions& base) {
  const FloorGrid grid(w, 0.1, false);
  const FetchReachability fetch(grid, w, base);
  Fetchability f;
  f.dock = fetch.dockReached();
  for (const auto& t : w.trolleys) f.trolleys.push_back(fetch.canFetch(TrolleyModel::handlePose(t.pose)));
  return f;
}

std::vector<bool> fetchableAt(const World& w, const BaseOptions& base, const std::vector<Pose2>& poses) {
  std::vector<bool> out;
  if (poses.empty()) return out;
  const FloorGrid grid(w, 0.1, false);
  const FetchReachability fetch(grid, w, base);
  for (const Pose2& p : poses) out.push_back(fetch.canFetch(TrolleyModel::handlePose(p)));
  return out;
}

void placeTrolleys(World& w, int n, uint64_t seed, const BaseOptions& base, const std::vector<Polygon2>& rooms) {
  if (n <= 0) return;
  Rng rng(seed);
  FloorGrid grid(w, 0.1, false);
  // Cells the rear axle can reach: clearance of half the base's width plus a margin.
  const auto cspace = grid.clearanceMask(base.width / 2 + 0.1);
  const auto reach = grid.floodFill(cspace, w.start.position());
  std::vector<int> candidates;
  for (size_t i = 0; i < reach.size(); ++i)
    if (grid.freeMask()[i]) candidates.push_back(static_cast<int>(i));
  std::vector<const Prism*> furniture;
  for (const auto& s : w.solids)
    if (s.label == PointClass::kObstacle && s.touchesFloor()) furniture.push_back(&s);
  const Polygon2 body = base.footprint();
  std::vector<Polygon2> lanes;               // base footprints along each placed trolley's approach
  std::unique_ptr<FetchReachability> fetch;  // built when the first candidate gets that far
  int placed = 0;
  for (int attempt = 0; attempt < 20000 && placed < n; ++attempt) {
    Pose2 pose;
    // Trolleys take turns: anywhere in free space, parked behind a piece of
    // furniture (out of the robot's direct view), inside one of the rooms.
    if (placed % 3 == 2 && !rooms.empty()) {
      const Polygon2& room = rooms[rng.uniformInt(0, static_cast<int>(rooms.size()) - 1)];
      Vec2 lo = room[0], hi = room[0];
      for (const auto& v : room) {
        lo = lo.cwiseMin(v);
        hi = hi.cwiseMax(v);
      }
      pose = {rng.uniform(lo.x(), hi.x()), rng.uniform(lo.y(), hi.y()), rng.uniform(-M_PI, M_PI)};
      if (!pointInPolygon(room, pose.position())) continue;
    } else if (placed % 3 == 1 && !furniture.empty()) {
      const Prism* f = furniture[rng.uniformInt(0, static_cast<int>(furniture.size()) - 1)];
      const double a = rng.uniform(-M_PI, M_PI);
      const double d = f->boundingRadius() + rng.uniform(0.5, 1.0);
      pose = {f->center.x() + d * std::cos(a), f->center.y() + d * std::sin(a), rng.uniform(-M_PI, M_PI)};
    } else {
      const Vec2 c = grid.cellCenter(candidates[rng.uniformInt(0, static_cast<int>(candidates.size()) - 1)]);
      pose = {c.x(), c.y(), rng.uniform(-M_PI, M_PI)};
    }
    if (!trolleyPlacementProblem(w, pose).empty()) continue;
    const Polygon2 fp = TrolleyModel::footprint(pose);
    if (clearanceTo(w, fp, 0.3) < 0.3) continue;
    if (convexPolygonIntersectsDisc(fp, w.dock.pose.position(), w.dock.radius + 1.5)) continue;
    if (convexPolygonIntersectsDisc(fp, w.start.position(), 2.5)) continue;
    bool near_trolley = false;
    for (const auto& t : w.trolleys) near_trolley |= (t.pose.position() - pose.position()).norm() < 1.5;
    for (const auto& lane : lanes) near_trolley |= convexPolygonsOverlap(lane, fp);
    if (near_trolley) continue;
    // The base must fit at the grasp pose and 1.5 m behind it (the approach lane).
    const Pose2 handle = TrolleyModel::handlePose(pose);
    bool lane_ok = true;
    std::vector<Polygon2> lane;
    for (double back = 0.0; back <= 1.5 && lane_ok; back += 0.25) {
      const Pose2 grasp_base{handle.x - (base.front_overhang + back) * std::cos(handle.yaw),
                             handle.y - (base.front_overhang + back) * std::sin(handle.yaw), handle.yaw};
      const int cell = grid.cellIndex(grasp_base.position());
      lane_ok = cell >= 0 && reach[cell];
      const Polygon2 bfp = transformPolygon(grasp_base, body);
      lane.push_back(bfp);
      lane_ok = lane_ok && clearanceTo(w, bfp, 0.05) >= 0.05;
      for (const auto& t : w.trolleys)
        lane_ok = lane_ok && !convexPolygonsOverlap(bfp, TrolleyModel::footprint(t.pose));
    }
    if (!lane_ok) continue;
    // And the body itself must get there, and back to the dock holding the
    // trolley: the disc above lets a 0.6 m wide, 1.2 m long base with a
    // 1.17 m turning radius through a 0.8 m door into a strip it cannot turn in.
    if (!fetch) fetch = std::make_unique<FetchReachability>(grid, w, base);
    if (!fetch->canFetch(handle)) continue;
    // Nor may it cut off its own approach or another trolley's: a trolley
    // parked just inside a room's only door, its handle towards the room,
    // leaves its lane behind itself. Every lane's far end must still be
    // reached with all the trolleys standing (each is taken home alone, so
    // the way back holding one is canFetch's, without the others).
    FloorGrid with_trolleys = grid;
    std::vector<Pose2> parked;
    for (const auto& t : w.trolleys) parked.push_back(t.pose);
    parked.push_back(pose);
    for (const auto& p : parked) with_trolleys.occupy(TrolleyModel::footprint(p));
    const auto reach_now =
        with_trolleys.floodFill(with_trolleys.clearanceMask(base.width / 2 + 0.1), w.start.position());
    bool lanes_open = true;
    for (const auto& p : parked) {
      const int cell = grid.cellIndex(TrolleyModel::handlePose(p).transform({-(base.front_overhang + 1.5), 0.0}));
      lanes_open = lanes_open && cell >= 0 && reach_now[cell];
    }
    if (!lanes_open) continue;
    lanes.insert(lanes.end(), lane.begin(), lane.end());
    w.trolleys.push_back({pose});
    ++placed;
  }
  if (placed < n) {
    throw InputError(w.source, "could only place " + std::to_string(placed) + " of " + std::to_string(n) +
                                   " trolleys where the robot can fetch them (reachable free space with a clear "
                                   "approach lane, the base able to drive there and back to the dock holding one)");
  }
}

}  // namespace trolleybot::hw::sim
