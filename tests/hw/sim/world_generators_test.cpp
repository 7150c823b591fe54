#include <gtest/gtest.h>

#include <algorithm>

#include "hw/sim/floor_grid.h"
#include "hw/sim/ray_caster.h"
#include "hw/sim/simulator.h"
#include "hw/sim/trolley_model.h"
#include "hw/sim/world_io.h"

namespace trolleybot::hw::sim {
namespace {

struct Spec {
  std::string kind;
  uint64_t seed;
  int trolleys;
};
void PrintTo(const Spec& s, std::ostream* os) { *os << s.kind << " seed " << s.seed << " trolleys " << s.trolleys; }

class Generator : public ::testing::TestWithParam<Spec> {
 protected:
  World make() const {
    const Spec s = GetParam();
    return loadWorld("gen:" + s.kind + "?seed=" + std::to_string(s.seed) + "&trolleys=" + std::to_string(s.trolleys));
  }
};

TEST_P(Generator, FreeSpaceIsOneConnectedRegion) {
  const World w = make();
  const FloorGrid grid(w, 0.1, false);
  std::vector<int> sizes;
  const std::vector<int> label = grid.components(&sizes);
  // Regions touching the grid's border are outside the building's outer walls.
  std::vector<bool> outside(sizes.size(), false);
  for (int y = 0; y < grid.ny(); ++y)
    for (int x = 0; x < grid.nx(); ++x)
      if ((x == 0 || y == 0 || x == grid.nx() - 1 || y == grid.ny() - 1) && label[y * grid.nx() + x] >= 0)
        outside[label[y * grid.nx() + x]] = true;
  std::vector<int> inside;
  for (size_t i = 0; i < sizes.size(); ++i)
    if (!outside[i]) inside.push_back(sizes[i]);
  ASSERT_FALSE(inside.empty());
  std::sort(inside.rbegin(), inside.rend());
  EXPECT_GT(inside[0] * 0.01, GetParam().kind == "office" ? 250.0 : 3000.0);
  // Everything inside but rasterisation slivers (< 0.25 m²) is one region.
  for (size_t i = 1; i < inside.size(); ++i) EXPECT_LT(inside[i] * 0.01, 0.25) << "region " << i;
}

TEST_P(Generator, TrolleysAndDockAreReachableByTheFootprint) {
  const World w = make();
  const BaseOptions base;
  EXPECT_EQ(static_cast<int>(w.trolleys.size()), GetParam().trolleys);
  FloorGrid grid(w, 0.1, true);
  const auto cspace = grid.clearanceMask(base.width / 2 + 0.05);
  const auto reach = grid.floodFill(cspace, w.start.position());
  ASSERT_TRUE(reach[grid.cellIndex(w.start.position())]);
  EXPECT_TRUE(reach[grid.cellIndex(w.dock.pose.position())]);
  // The base fits at each trolley's grasp pose (gripper on the handle) without
  // touching anything, and that pose is connected to the start.
  Simulator sim(w, SimOptions{}, 1);
  for (size_t i = 0; i < w.trolleys.size(); ++i) {
    const Pose2 h = TrolleyModel::handlePose(w.trolleys[i].pose);
    const Pose2 grasp{h.x - base.front_overhang * std::cos(h.yaw), h.y - base.front_overhang * std::sin(h.yaw), h.yaw};
    EXPECT_FALSE(sim.collidesAt(grasp)) << "trolley " << i;
    EXPECT_TRUE(reach[grid.cellIndex(grasp.position())]) << "trolley " << i;
    EXPECT_TRUE(trolleyPlacementProblem(w, w.trolleys[i].pose, static_cast<int>(i)).empty());
  }
}

TEST_P(Generator, SameSeedSameWorldOtherSeedOtherWorld) {
  const World a = make(), b = make();
  ASSERT_EQ(a.solids.size(), b.solids.size());
  for (size_t i = 0; i < a.solids.size(); ++i) EXPECT_EQ(a.solids[i].center, b.solids[i].center);
  const Spec s = GetParam();
  const World c =
      loadWorld("gen:" + s.kind + "?seed=" + std::to_string(s.seed + 100) + "&trolleys=" + std::to_string(s.trolleys));
  bool differs = a.solids.size() != c.solids.size();
  for (size_t i = 0; !differs && i < a.solids.size(); ++i) differs = a.solids[i].center != c.solids[i].center;
  EXPECT_TRUE(differs);
}

TEST_P(Generator, HasTheStructureItPromises) {
  const World w = make();
  int pillars = 0, furniture = 0, walls = 0;
  for (const auto& s : w.solids) {
    pillars += s.label == PointClass::kPillar;
    furniture += s.label == PointClass::kObstacle;
    walls += s.label == PointClass::kWall;
  }
  EXPECT_GT(pillars, 0);
  EXPECT_GT(furniture, 5);
  EXPECT_GT(walls, 10);
  // Two ceiling heights.
  ASSERT_FALSE(w.ceiling_regions.empty());
  EXPECT_NE(w.ceiling_regions[0].height, w.default_ceiling);
  const Vec2 ext = w.bounds_max - w.bounds_min;
  if (GetParam().kind == "office") {
    EXPECT_NEAR(ext.x(), 20.0, 1.0);
    EXPECT_NEAR(ext.y(), 20.0, 1.0);
  } else {
    EXPECT_NEAR(ext.x(), 100.0, 1.0);
    EXPECT_NEAR(ext.y(), 40.0, 1.0);
  }
}

TEST_P(Generator, GroundTruthRoomsCoverTheFloorWithoutOverlapping) {
  const World w = make();
  ASSERT_GE(w.rooms.size(), 3u);
  int corridors = 0;
  for (const auto& r : w.rooms) corridors += r.kind == GroundTruthRoom::Kind::kCorridor;
  EXPECT_EQ(corridors, 1);
  // Every reachable floor cell (sampled) lies in at most one room, and
  // almost all of it in one (doorways lie between rooms).
  FloorGrid floor(w, 0.25, false);
  int free = 0, in_one = 0;
  for (int y = 0; y < floor.ny(); ++y)
    for (int x = 0; x < floor.nx(); ++x) {
      if (!floor.freeMask()[static_cast<size_t>(y) * floor.nx() + x]) continue;
      const Vec2 c = floor.origin() + Vec2((x + 0.5) * 0.25, (y + 0.5) * 0.25);
      if (c.x() < 0 || c.y() < 0 || c.x() > w.bounds_max.x() - 0.3 || c.y() > w.bounds_max.y() - 0.3) continue;
      ++free;
      int n = 0;
      for (const auto& r : w.rooms) n += pointInPolygon(r.polygon, c);
      EXPECT_LE(n, 1) << c.transpose();
      in_one += n == 1;
    }
  EXPECT_GT(in_one, 0.97 * free) << in_one << " of " << free;
}

TEST_P(Generator, SomeTrolleysAreHiddenFromTheStart) {
  const World w = make();
  RayCaster rc(w);
  int hidden = 0;
  const Vec2 o = w.start.position();
  for (const auto& t : w.trolleys) {
    const Vec2 d = t.pose.position() - o;
    std::vector<RayInterval> iv;
    rc.intervals(o, d.normalized(), d.norm(), &iv);
    for (const auto& i : iv) {
      if (i.trolley < 0 && i.z_min <= 0.5 && i.z_max >= 0.5 && i.t_in < d.norm() - 0.4) {
        ++hidden;
        break;
      }
    }
  }
  EXPECT_GT(hidden, 0);
}

INSTANTIATE_TEST_SUITE_P(Worlds, Generator,
                         ::testing::Values(Spec{"office", 1, 4}, Spec{"office", 7, 6}, Spec{"office", 23, 3},
                                           Spec{"terminal", 1, 8}, Spec{"terminal", 5, 12}),
                         [](const ::testing::TestParamInfo<Spec>& i) {
                           return i.param.kind + "_seed" + std::to_string(i.param.seed);
                         });

}  // namespace
}  // namespace trolleybot::hw::sim
