// The global polygonal obstacle layer: fusion (union of overlapping
// footprints, nothing new from a re-observation, noise does not grow it),
// pruning by a scan's free space (whole, partial, not where the free space
// stops at the obstacle, not next to the sensor), subtraction, the clearance
// query, degenerate input, and a moved obstacle pruned in the HybridMapper.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "hw/sim/rng.h"
#include "hw/sim/simulator.h"
#include "tests/world_model/test_rooms.h"
#include "world_model/hybrid_mapper.h"
#include "world_model/obstacle_layer.h"

namespace trolleybot::world_model {
namespace {

Polygon2 square(const Vec2& c, double half) { return rectanglePolygon(c - Vec2(half, half), c + Vec2(half, half)); }

/// Free space seen from `sensor`: `range` in every bin.
ScanFreeSpace everywhere(const Vec2& sensor, double range, int bins = 720) {
  ScanFreeSpace f;
  f.sensor = sensor;
  f.free_range.assign(bins, range);
  return f;
}

TEST(ObstacleLayer, OverlappingFootprintsAreJoinedDisjointOnesKeptApart) {
  ObstacleLayer layer({});
  EXPECT_EQ(layer.insert({square({0, 0}, 0.5)}, 1.0).added, 1);
  // Overlaps the first: one obstacle, the union (1 + 1 - 0.25 overlap).
  const ObstacleLayerStats s = layer.insert({square({0.5, 0.5}, 0.5)}, 2.0);
  EXPECT_EQ(s.merged, 1);
  ASSERT_EQ(layer.obstacles().size(), 1u);
  EXPECT_NEAR(layer.totalArea(), 1.75, 1e-9);
  EXPECT_EQ(layer.obstacles()[0].id, 1);
  EXPECT_EQ(layer.obstacles()[0].last_seen, 2.0);
  // Far away: a second obstacle.
  EXPECT_EQ(layer.insert({square({5, 5}, 0.3)}, 3.0).added, 1);
  ASSERT_EQ(layer.obstacles().size(), 2u);
  EXPECT_EQ(layer.obstacles()[1].id, 2);
  // A footprint bridging both joins them under the smaller id.
  EXPECT_EQ(layer.insert({rectanglePolygon({0.8, 0.8}, {5.0, 5.0})}, 4.0).merged, 1);
  ASSERT_EQ(layer.obstacles().size(), 1u);
  EXPECT_EQ(layer.obstacles()[0].id, 1);
  EXPECT_TRUE(layer.occupied({3.0, 3.0}));
  EXPECT_TRUE(layer.occupied({5.2, 5.2}));
  EXPECT_FALSE(layer.occupied({-1.0, 3.0}));
}

TEST(ObstacleLayer, ReobservationsWithSensorNoiseDoNotGrowTheLayer) {
  ObstacleLayer layer({});
  hw::sim::Rng rng(7);
  for (int i = 0; i < 200; ++i) {
    Polygon2 p = square({2, 3}, 0.4);
    for (Vec2& v : p) v += 0.01 * Vec2(rng.gaussian(), rng.gaussian());
    layer.insert({p}, i * 0.1);
  }
  ASSERT_EQ(layer.obstacles().size(), 1u);
  // 0.64 m² true; the first sighting plus what noise beyond the merge
  // tolerance added: well under the 0.8 m² of a 5 cm band around it.
  EXPECT_GT(layer.totalArea(), 0.6);
  EXPECT_LT(layer.totalArea(), 0.72);
  EXPECT_GT(layer.obstacles()[0].sightings, 150);
}

TEST(ObstacleLayer, FreeSpaceBeyondAnObstacleRemovesItWholeOrInPart) {
  // Whole: a box 3 m ahead, then a scan that sees 6 m in every direction.
  {
    ObstacleLayer layer({});
    layer.insert({square({3, 0}, 0.3)}, 0.0);
    const ObstacleLayerStats s = layer.prune(everywhere({0, 0}, 6.0));
    EXPECT_EQ(s.removed, 1);
    EXPECT_TRUE(layer.obstacles().empty());
  }
  // Not where the free space ends at the obstacle's face (it is still there).
  {
    ObstacleLayer layer({});
    layer.insert({square({3, 0}, 0.3)}, 0.0);
    const ObstacleLayerStats s = layer.prune(everywhere({0, 0}, 2.7));
    EXPECT_EQ(s.removed + s.pruned, 0);
    EXPECT_NEAR(layer.totalArea(), 0.36, 1e-9);
  }
  // In part: a 2 m wide obstacle whose upper half the scan sees through.
  {
    ObstacleLayer layer({});
    layer.insert({rectanglePolygon({3.0, -1.0}, {3.4, 1.0})}, 0.0);
    ScanFreeSpace f = everywhere({0, 0}, 2.9);
    const int n = static_cast<int>(f.free_range.size());
    for (int k = 0; k < n; ++k) {
      const double a = -M_PI + (k + 0.5) * 2 * M_PI / n;
      if (a > 0.0 && a < 1.0) f.free_range[k] = 6.0;
    }
    const ObstacleLayerStats s = layer.prune(f);
    EXPECT_EQ(s.pruned, 1);
    ASSERT_EQ(layer.obstacles().size(), 1u);
    EXPECT_TRUE(layer.occupied({3.2, -0.5}));
    EXPECT_FALSE(layer.occupied({3.2, 0.5}));
    EXPECT_NEAR(layer.totalArea(), 0.4, 0.06);  // the lower half and the eroded edge
  }
  // Not next to the sensor (low things may be under every beam there).
  {
    ObstacleLayer layer({});
    layer.insert({square({0.6, 0}, 0.1)}, 0.0);
    EXPECT_EQ(layer.prune(everywhere({0, 0}, 6.0)).removed, 0);
    EXPECT_EQ(layer.obstacles().size(), 1u);
  }
}

TEST(ObstacleLayer, PocketsNeverSeenFreeAreFilledSeenOnesStay) {
  // A 4 x 2 m counter seen from three sides: a C of 0.2 m strips.
  const std::vector<Polygon2> strips{rectanglePolygon({0, 0}, {4, 0.2}), rectanglePolygon({0, 0.1}, {0.2, 2}),
                                     rectanglePolygon({0.1, 1.8}, {4, 2})};
  for (const double share : {0.0, 1.0}) {
    SCOPED_TRACE(share);
    ObstacleLayer layer({});
    layer.insert(strips, 0.0);
    ASSERT_EQ(layer.obstacles().size(), 1u);
    const double before = layer.totalArea();
    EXPECT_NEAR(before, 4 * 0.2 * 2 + 1.6 * 0.2, 1e-9);
    int asked = 0;
    layer.fillPockets([&](const Polygon2&) {
      ++asked;
      return share;
    });
    EXPECT_EQ(asked, 1);
    if (share == 0.0) {
      EXPECT_NEAR(layer.totalArea(), 8.0, 1e-9);  // never seen inside: the whole counter
      EXPECT_TRUE(layer.occupied({2.0, 1.0}));
    } else {
      EXPECT_NEAR(layer.totalArea(), before, 1e-9);  // the bay was seen free
      EXPECT_FALSE(layer.occupied({2.0, 1.0}));
    }
    // Unchanged obstacles are not looked at again.
    layer.fillPockets([&](const Polygon2&) {
      ++asked;
      return share;
    });
    EXPECT_EQ(asked, 1);
  }
}

TEST(ObstacleLayer, SubtractCutsAndSplits) {
  ObstacleLayer layer({});
  layer.insert({rectanglePolygon({0, 0}, {3, 1})}, 0.0);
  // A strip through the middle: two pieces, the larger keeps the id.
  const ObstacleLayerStats s = layer.subtract(rectanglePolygon({1.8, -1}, {2.2, 2}));
  EXPECT_EQ(s.pruned, 1);
  ASSERT_EQ(layer.obstacles().size(), 2u);
  EXPECT_EQ(layer.obstacles()[0].id, 1);
  EXPECT_NEAR(layer.obstacles()[0].area(), 1.8, 1e-9);
  EXPECT_NEAR(layer.obstacles()[1].area(), 0.8, 1e-9);
  EXPECT_EQ(layer.obstacles()[1].id, 2);
  // All of it.
  EXPECT_EQ(layer.subtract(rectanglePolygon({-1, -1}, {4, 2})).removed, 2);
  EXPECT_TRUE(layer.obstacles().empty());
}

TEST(ObstacleLayer, ClearanceIsTheDistanceToTheNearestObstacle) {
  ObstacleLayer layer({});
  layer.insert({square({0, 0}, 0.5), square({4, 0}, 0.5)}, 0.0);
  EXPECT_NEAR(layer.clearance({1.5, 0.0}), 1.0, 1e-12);
  EXPECT_NEAR(layer.clearance({3.0, 0.0}), 0.5, 1e-12);
  EXPECT_NEAR(layer.clearance({0.5 + 3.0, 0.5 + 4.0}), 4.0, 1e-9);  // to the second's corner (3-4-5)
  EXPECT_EQ(layer.clearance({0.1, 0.2}), 0.0);
  EXPECT_EQ(layer.clearance({2.0, 10.0}, 1.0), 1.0);  // nothing within the range asked
}

TEST(ObstacleLayer, DegeneratePolygonsAreRejectedNotThrown) {
  ObstacleLayer layer({});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Polygon2> bad{
      {},
      {{0, 0}, {1, 1}},
      {{0, 0}, {1, 1}, {2, 2}, {3, 3}},   // collinear
      {{0, 0}, {1, 0}, {1, 0}, {0, 0}},   // zero area
      {{0, 0}, {1, 1}, {1, 0}, {0, 1}},   // a bow tie
      {{0, 0}, {nan, 0}, {1, 1}},         // not finite
      {{0, 0}, {0.01, 0}, {0.01, 0.01}},  // below min_area
  };
  const ObstacleLayerStats s = layer.insert(bad, 0.0);
  EXPECT_EQ(s.rejected, static_cast<int>(bad.size()));
  EXPECT_TRUE(layer.obstacles().empty());
  // A clockwise square with a repeated vertex is repaired, not rejected.
  EXPECT_EQ(layer.insert({{{0, 0}, {0, 1}, {0, 1}, {1, 1}, {1, 0}}}, 0.0).added, 1);
  EXPECT_GT(signedArea(layer.obstacles()[0].polygon), 0.0);
  EXPECT_TRUE(layer.subtract({{0, 0}, {1, 1}, {1, 0}, {0, 1}}).removed == 0);  // bad cut: nothing happens
  EXPECT_EQ(layer.prune(ScanFreeSpace{}).removed, 0);                          // no bins
}

TEST(ObstacleLayer, ThousandsOfRandomOperationsKeepEveryPolygonValid) {
  // Overlapping, touching, nearly collinear and sliver footprints, cut by
  // random fans and areas and closed over random pockets: never a crash,
  // every obstacle a simple counter-clockwise polygon above min_area, ids
  // ascending and below the next id.
  ObstacleLayer layer({});
  hw::sim::Rng rng(11);
  auto randomPolygon = [&](const Vec2& c, double size) {
    Polygon2 p;
    const int n = 3 + static_cast<int>(rng.uniform() * 6);
    for (int i = 0; i < n; ++i) {
      const double a = 2 * M_PI * i / n + rng.uniform(-0.3, 0.3);
      const double r = size * rng.uniform(0.2, 1.0);
      // Snap to a 1 cm grid now and then: exactly touching edges and vertices.
      Vec2 v = c + r * Vec2(std::cos(a), std::sin(a));
      if (rng.bernoulli(0.5)) v = (v * 100.0).array().round() / 100.0;
      p.push_back(v);
    }
    return p;
  };
  for (int step = 0; step < 600; ++step) {
    std::vector<Polygon2> f;
    for (int k = 0; k < 4; ++k)
      f.push_back(randomPolygon({rng.uniform(0, 6), rng.uniform(0, 6)}, rng.uniform(0.05, 1.2)));
    f.push_back(rectanglePolygon({1.0, 1.0}, {1.0 + rng.uniform(0.01, 2.0), 1.02}));  // slivers on one line
    layer.insert(f, step * 0.1);
    if (step % 3 == 0) {
      ScanFreeSpace free = everywhere({rng.uniform(-2, 8), rng.uniform(-2, 8)}, 0.0, 360);
      for (double& r : free.free_range) r = rng.uniform(0.0, 6.0);
      layer.prune(free);
    }
    if (step % 5 == 0) layer.subtract(randomPolygon({rng.uniform(0, 6), rng.uniform(0, 6)}, 0.8));
    layer.fillPockets([&](const Polygon2&) { return rng.uniform(); });
  }
  ASSERT_FALSE(layer.obstacles().empty());
  int previous = 0;
  for (const MapObstacle& o : layer.obstacles()) {
    EXPECT_EQ(repairPolygon(o.polygon).size(), o.polygon.size()) << "obstacle " << o.id;
    EXPECT_GT(signedArea(o.polygon), 0.0);
    EXPECT_GE(o.area(), layer.options().min_area);
    EXPECT_GT(o.id, previous);
    EXPECT_LT(o.id, layer.nextId());
    previous = o.id;
  }
}

TEST(ObstacleLayer, ScanFreeSpaceIsTheNearestBandReturnPerBin) {
  // Two returns in the bin straight ahead (the nearer counts), one above
  // the band (ignored), one behind.
  const std::vector<Vec2> pts{{3, 0}, {5, 0.01}, {2, 0.02}, {-4, 0.01}};
  const std::vector<double> z{0.5, 0.5, 2.5, 0.5};
  const ScanFreeSpace f = scanFreeSpace({0, 0}, pts, z, 0.1, 1.2, 6.0, 4);
  ASSERT_EQ(f.free_range.size(), 4u);
  EXPECT_DOUBLE_EQ(f.free_range[2], 3.0);   // bin [0, pi/2)
  EXPECT_DOUBLE_EQ(f.free_range[1], 0.0);   // nothing seen there
  EXPECT_NEAR(f.free_range[3], 4.0, 1e-4);  // [pi/2, pi): the return at (-4, 0.01)
}

TEST(ObstacleLayer, TheMapperPrunesAnObstacleThatMoved) {
  // A cabinet 4 m ahead of the robot; after a few scans it is taken away
  // (a second simulator without it, the same mapper).
  const Vec2 cabinet{8.0, 4.0};
  auto withCabinet = [&](bool present) {
    return testing::walledRoom([&](hw::sim::World& w) {
      if (present)
        w.solids.push_back(hw::sim::Prism::box(cabinet, {1.2, 0.6}, 0.0, 0.0, 1.0, hw::sim::PointClass::kObstacle));
    });
  };
  HybridMapper m({}, RobotModel{});
  auto run = [&](const hw::sim::World& w, int steps) {
    hw::sim::Simulator sim(w, {}, 5);
    for (int i = 0; i < steps; ++i) {
      sim.step();
      while (auto scan = sim.pollScan()) m.update(*scan);
    }
  };
  // The LiDAR sees the cabinet's front (x = 7.4) from the robot.
  const Vec2 front = cabinet - Vec2(0.58, 0.0);
  auto covered = [&]() {
    for (const MapObstacle& o : m.map().obstacle_layer)
      if ((pointInPolygon(o.polygon, front) || distanceToPolygonBoundary(o.polygon, front) < 0.05)) return true;
    return false;
  };
  run(withCabinet(true), 20);
  ASSERT_TRUE(covered());
  EXPECT_LT(m.map().clearance(front), 0.05);
  run(withCabinet(false), 20);
  EXPECT_FALSE(covered());
  EXPECT_GT(m.map().clearance(front, 2.0), 0.3);
}

}  // namespace
}  // namespace trolleybot::world_model
