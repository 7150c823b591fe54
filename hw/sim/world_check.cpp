// Checks every world passes where it enters (loadWorld, the YAML reader):
// its size, finite numbers, solids under the ceiling, and a start, dock and
// trolleys inside the building.

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "common/errors.h"
#include "common/text.h"
#include "hw/sim/floor_grid.h"
#include "hw/sim/world_io.h"

namespace trolleybot::hw::sim {

namespace {

bool finite(const Vec2& p) { return std::isfinite(p.x()) && std::isfinite(p.y()); }
bool finite(const Pose2& p) { return p.isFinite(); }

std::string km(double m) { return std::to_string(static_cast<long long>(std::llround(m))) + " m"; }

/// Where the building is: inside the bounding box of its walls and
/// obstacles (a pose beyond it would only grow the world's box), and not
/// inside a solid. A building whose outline is not a rectangle has outside
/// corners inside the box; those pass (documented in docs/worlds.md).
class BuildingInterior {
 public:
  explicit BuildingInterior(const World& world) {
    lo_ = Vec2(std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity());
    hi_ = -lo_;
    for (const Prism& s : world.solids)
      for (const Vec2& v : s.footprint()) {
        lo_ = lo_.cwiseMin(v);
        hi_ = hi_.cwiseMax(v);
      }
    World framed = world;
    framed.bounds_min = lo_;
    framed.bounds_max = hi_;
    const Vec2 ext = hi_ - lo_;
    // A resolution that keeps the raster below ~4 M cells however large the world.
    grid_ = std::make_unique<FloorGrid>(framed, std::max(0.05, std::max(ext.x(), ext.y()) / 2000.0), false);
  }

  /// "" when p is on free floor inside the building's box.
  std::string problem(const Vec2& p) const {
    if (!finite(p)) return "is not a finite position";
    if (p.x() < lo_.x() || p.y() < lo_.y() || p.x() > hi_.x() || p.y() > hi_.y())
      return "lies outside the building (beyond the box of its walls and obstacles, x " + fixed(lo_.x(), 1) + " .. " +
             fixed(hi_.x(), 1) + " m, y " + fixed(lo_.y(), 1) + " .. " + fixed(hi_.y(), 1) + " m)";
    const int cell = grid_->cellIndex(p);
    if (cell >= 0 && !grid_->isFree(cell)) return "lies inside a wall or an obstacle";
    return "";
  }

 private:
  Vec2 lo_, hi_;
  std::unique_ptr<FloorGrid> grid_;
};

}  // namespace

std::vector<WorldProblem> worldProblems(const World& w) {
  std::vector<WorldProblem> out;
  auto far = [](const Vec2& p) {
    return !finite(p) || std::abs(p.x()) > kMaxWorldExtent || std::abs(p.y()) > kMaxWorldExtent;
  };
  const std::string limit =
      "beyond the simulator's extent (every coordinate within " + km(kMaxWorldExtent) + " of the origin)";
  for (size_t i = 0; i < w.solids.size(); ++i) {
    const Prism& s = w.solids[i];
    const std::string id = "solids[" + std::to_string(i) + "]";
    bool bad = !finite(s.center) || !std::isfinite(s.z_min) || !(s.boundingRadius() < 2 * kMaxWorldExtent);
    for (const Vec2& v : s.footprint()) bad |= far(v);
    if (bad) {
      out.push_back({id, "reaches " + limit});
      continue;
    }
    const double ceiling = w.ceilingAt(s.center);
    if (s.z_min >= ceiling)
      out.push_back({id, "starts at " + std::to_string(s.z_min) + " m, at or above the ceiling (" +
                             std::to_string(ceiling) + " m)"});
  }
  if (!out.empty()) return out;  // the checks below raster the world
  if (!(w.default_ceiling > 0.0)) out.push_back({"ceiling", "must be positive"});
  for (size_t i = 0; i < w.ceiling_regions.size(); ++i)
    for (const Vec2& v : w.ceiling_regions[i].polygon)
      if (far(v)) out.push_back({"ceiling.regions[" + std::to_string(i) + "]", "reaches " + limit});
  if (!finite(w.start) || far(w.start.position())) out.push_back({"start", "is " + limit});
  if (!finite(w.dock.pose) || far(w.dock.pose.position())) out.push_back({"dock", "is " + limit});
  for (size_t i = 0; i < w.trolleys.size(); ++i)
    if (!finite(w.trolleys[i].pose) || far(w.trolleys[i].pose.position()))
      out.push_back({"trolleys[" + std::to_string(i) + "]", "is " + limit});
  if (!out.empty()) return out;
  const BuildingInterior interior(w);
  if (auto why = interior.problem(w.start.position()); !why.empty()) out.push_back({"start", "the start pose " + why});
  if (auto why = interior.problem(w.dock.pose.position()); !why.empty()) out.push_back({"dock", "the dock " + why});
  for (size_t i = 0; i < w.trolleys.size(); ++i) {
    const std::string id = "trolleys[" + std::to_string(i) + "]";
    const std::string outside = interior.problem(w.trolleys[i].pose.position());
    if (!outside.empty() && outside.find("outside") != std::string::npos)
      out.push_back({id, "trolley " + std::to_string(i) + " " + outside});
    else if (auto overlap = trolleyPlacementProblem(w, w.trolleys[i].pose, static_cast<int>(i)); !overlap.empty())
      out.push_back({id, "trolley " + std::to_string(i) + " " + overlap});
    else if (!outside.empty())
      out.push_back({id, "trolley " + std::to_string(i) + " " + outside});
  }
  return out;
}

void validateWorld(const World& world, const std::string& where) {
  const auto problems = worldProblems(world);
  if (!problems.empty()) throw InputError(where, problems.front().element + ": " + problems.front().what);
}

std::string poseProblem(const World& world, const Pose2& pose, const BaseOptions& base) {
  if (!finite(pose)) return "is not a finite pose";
  if (std::abs(pose.x) > kMaxWorldExtent || std::abs(pose.y) > kMaxWorldExtent) return "is beyond the world";
  const BuildingInterior interior(world);
  if (auto why = interior.problem(pose.position()); !why.empty()) return "the pose " + why;
  // The base's footprint against every solid it would collide with.
  const Polygon2 fp = transformPolygon(pose, base.footprint());
  for (const Prism& s : world.solids)
    if (s.z_min < base.body_height && convexPolygonsOverlap(fp, s.footprint()))
      return std::string("the robot there would overlap ") + withArticle(toString(s.label));
  return "";
}

}  // namespace trolleybot::hw::sim
