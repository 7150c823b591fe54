#include "world_model/cloud_segmenter.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <limits>
#include <random>

#include "common/errors.h"
#include "eval/segmentation_eval.h"
#include "hw/sim/simulator.h"
#include "hw/sim/world_io.h"
#include "test_rooms.h"

namespace trolleybot::world_model {
namespace {

using hw::sim::PointClass;

// ---------------------------------------------------------------------------
// Synthetic scans of analytic scenes: a floor height field and a ceiling,
// marched along each beam of a 64 x 1024, ±45° sensor at 1 m.

struct SceneScan {
  Scan scan;
  std::vector<int> truth;  // 1 floor, 2 ceiling, 3 other
};

SceneScan marchScene(const std::function<double(double, double)>& floor,
                     const std::function<double(double, double)>& ceiling, double noise = 0.0, int cols = 1024) {
  SceneScan out;
  Scan& s = out.scan;
  s.rows = 64;
  s.cols = cols;
  s.sensor_height = 1.0;
  s.max_range = 10.0;
  s.points.assign(64 * cols, Eigen::Vector3f::Constant(std::nanf("")));
  s.range.assign(64 * cols, 0.0f);
  out.truth.assign(64 * cols, 0);
  std::mt19937 rng(7);
  std::normal_distribution<double> n(0.0, noise);
  for (int r = 0; r < 64; ++r) {
    const double e = M_PI / 4 - r * (M_PI / 2) / 63;
    s.row_elevation.push_back(static_cast<float>(e));
    for (int c = 0; c < cols; ++c) {
      const double a = 2 * M_PI * c / cols;
      for (double t = 0.05; t < 10.0; t += 0.005) {
        const double x = t * std::cos(e) * std::cos(a), y = t * std::cos(e) * std::sin(a), z = 1.0 + t * std::sin(e);
        const double f = floor(x, y), h = ceiling(x, y);
        if (z <= f || z >= h) {
          const double rg = t + (noise > 0 ? n(rng) : 0.0);
          const int i = r * cols + c;
          s.range[i] = static_cast<float>(rg);
          s.points[i] =
              Eigen::Vector3f(rg * std::cos(e) * std::cos(a), rg * std::cos(e) * std::sin(a), rg * std::sin(e));
          out.truth[i] = z <= f ? 1 : 2;
          break;
        }
      }
    }
  }
  return out;
}

double fraction(const SceneScan& sc, const SegmentedScan& r, int truth, SegmentClass want) {
  long n = 0, ok = 0;
  for (size_t i = 0; i < sc.truth.size(); ++i) {
    if (sc.truth[i] != truth) continue;
    ++n;
    ok += r.label[i] == want;
  }
  return n ? static_cast<double>(ok) / n : 1.0;
}

const CloudSegmenter& segmenter() {
  static const CloudSegmenter s{CloudSegmenterOptions{}};
  return s;
}

TEST(CloudSegmenter, FlatFloorAndCeilingAreRemoved) {
  const SceneScan sc = marchScene([](double, double) { return 0.0; }, [](double, double) { return 3.0; }, 0.01);
  const SegmentedScan r = segmenter().segment(sc.scan);
  EXPECT_GT(fraction(sc, r, 1, SegmentClass::kGround), 0.99);
  EXPECT_GT(fraction(sc, r, 2, SegmentClass::kCeiling), 0.99);
  ASSERT_FALSE(r.h_ceiling.levels.empty());
  EXPECT_NEAR(r.h_ceiling.levels.back(), 3.0, 0.02);
  EXPECT_NEAR(r.h_ceiling.heightAt({2.0, 1.0}), 3.0, 0.02);
}

TEST(CloudSegmenter, RampBelowThetaThreshIsGround) {
  // A 4° ramp rising towards +x from x = 1 m (below θ_thresh = 6°).
  const double slope = std::tan(4.0 * M_PI / 180);
  const SceneScan sc = marchScene([&](double x, double) { return x > 1.0 ? (x - 1.0) * slope : 0.0; },
                                  [](double, double) { return 4.0; }, 0.005);
  const SegmentedScan r = segmenter().segment(sc.scan);
  EXPECT_GT(fraction(sc, r, 1, SegmentClass::kGround), 0.97);
}

TEST(CloudSegmenter, FloorAfterAStepIsANewGroundCluster) {
  // A 0.15 m step up at x = 3 m: the upper floor starts a new cluster (Eq. 1).
  const SceneScan sc =
      marchScene([](double x, double) { return x > 3.0 ? 0.15 : 0.0; }, [](double, double) { return 3.0; });
  const SegmentedScan r = segmenter().segment(sc.scan);
  long upper = 0, upper_ground = 0;
  for (size_t i = 0; i < sc.truth.size(); ++i) {
    if (sc.truth[i] != 1) continue;
    const Eigen::Vector3d m = mapPoint(sc.scan, static_cast<int>(i));
    if (m.x() > 3.3 && m.z() > 0.1) {
      ++upper;
      upper_ground += r.label[i] == SegmentClass::kGround;
    }
  }
  ASSERT_GT(upper, 1000);
  EXPECT_GT(static_cast<double>(upper_ground) / upper, 0.95);
}

// ---------------------------------------------------------------------------
// Scenes from the simulator, scored against its labels.

hw::sim::World roomWith(const std::function<void(hw::sim::World&)>& add) { return testing::walledRoom(add); }

eval::SegmentationCounts scoreAt(const hw::sim::World& w, const Pose2& pose) {
  hw::sim::SimOptions o;
  hw::sim::World world = w;
  world.start = pose;
  hw::sim::Simulator sim(world, o, 1);
  eval::SegmentationCounts c;
  c.add(*sim.lastScan(), segmenter().segment(sim.lastScan()->scan));
  return c;
}

TEST(CloudSegmenter, TwoCeilingHeightsGiveTwoLevels) {
  const hw::sim::World w = roomWith([](hw::sim::World& room) {
    room.ceiling_regions.push_back({rectanglePolygon({6, 0}, {12, 8}), 4.5});
  });
  hw::sim::World world = w;
  world.start = {5.0, 4.0, 0.0};
  hw::sim::Simulator sim(world, hw::sim::SimOptions{}, 1);
  const SegmentedScan r = segmenter().segment(sim.lastScan()->scan);
  ASSERT_GE(r.h_ceiling.levels.size(), 2u);
  EXPECT_NEAR(r.h_ceiling.levels.front(), 3.0, 0.05);
  EXPECT_NEAR(r.h_ceiling.levels.back(), 4.5, 0.05);
  EXPECT_NEAR(r.h_ceiling.heightAt({3.0, 4.0}), 3.0, 0.05);
  EXPECT_NEAR(r.h_ceiling.heightAt({9.0, 4.0}), 4.5, 0.05);
  eval::SegmentationCounts c;
  c.add(*sim.lastScan(), r);
  EXPECT_GT(c.removalRecall(), 0.97);
  EXPECT_GT(c.removalPrecision(), 0.97);
}

TEST(CloudSegmenter, PillarInFrontOfAWallIsNotAWall) {
  const hw::sim::World w = roomWith([](hw::sim::World& room) {
    room.solids.push_back(hw::sim::Prism::cylinder({7.5, 4.0}, 0.3, 0.0, hw::sim::kToCeiling, PointClass::kPillar));
  });
  const eval::SegmentationCounts c = scoreAt(w, {4.0, 4.0, 0.0});
  ASSERT_GT(c.pillar_truth, 200);
  EXPECT_GT(c.pillarsKept(), 0.9);
  EXPECT_GT(c.wallPrecision(), 0.95);
  EXPECT_GT(c.wallRecall(), 0.9);
}

TEST(CloudSegmenter, TrolleyNearAWallIsNonArchitectural) {
  const hw::sim::World w = roomWith([](hw::sim::World& room) { room.trolleys.push_back({{9.0, 7.1, 0.0}}); });
  const eval::SegmentationCounts c = scoreAt(w, {6.0, 5.0, 0.5});
  ASSERT_GT(c.trolley_truth, 100);
  EXPECT_GT(c.trolleysKept(), 0.98);
}

TEST(CloudSegmenter, FloorStripBeforeANearWallIsGround) {
  // Facing a wall 1.1 m from the sensor (the lowest beam meets the floor at
  // 1.0 m): the floor between the robot and the wall is a strip of two to
  // four rows, too short for any column window.
  const hw::sim::World w = roomWith([](hw::sim::World&) {});
  const eval::SegmentationCounts c = scoreAt(w, {1.5, 4.0, M_PI});
  ASSERT_GT(c.floor_ceiling_truth, 10000);
  EXPECT_GT(c.removalRecall(), 0.99);
  EXPECT_GT(c.removalPrecision(), 0.98);
}

/// A 3 m room (x < 6) opening under a 2.6 m lintel into a 5 m hall with a
/// pillar and a trolley in the opening's view.
hw::sim::World roomAndHall(bool trolley_in_doorway) {
  hw::sim::World w;
  w.source = "test";
  w.default_ceiling = 3.0;
  w.ceiling_regions.push_back({rectanglePolygon({6.0, 0.0}, {18.0, 8.0}), 5.0});
  w.solids.push_back(hw::sim::Prism::wall({0, 0}, {18, 0}, 0.2));
  w.solids.push_back(hw::sim::Prism::wall({18, 0}, {18, 8}, 0.2));
  w.solids.push_back(hw::sim::Prism::wall({18, 8}, {0, 8}, 0.2));
  w.solids.push_back(hw::sim::Prism::wall({0, 8}, {0, 0}, 0.2));
  w.solids.push_back(hw::sim::Prism::wall({6, 0}, {6, 2.5}, 0.2));
  w.solids.push_back(hw::sim::Prism::wall({6, 5.5}, {6, 8}, 0.2));
  w.solids.push_back(hw::sim::Prism::box({6.0, 4.0}, {0.2, 3.0}, 0.0, 2.6, hw::sim::kToCeiling, PointClass::kWall));
  w.solids.push_back(hw::sim::Prism::cylinder({11.0, 4.6}, 0.3, 0.0, hw::sim::kToCeiling, PointClass::kPillar));
  if (trolley_in_doorway) w.trolleys.push_back({{6.0, 3.4, M_PI / 2}});
  w.start = {2.0, 4.0, 0.0};
  w.dock = {{1.0, 1.0, 0.0}, 0.5};
  w.fitBounds(0.5);
  return w;
}

TEST(CloudSegmenter, HigherCeilingSeenUnderALintelIsACeiling) {
  // Through the opening the robot sees a strip of the hall's 5 m ceiling,
  // 2 m above its own: more than h_thresh, a new ceiling level all the same.
  hw::sim::World world = roomAndHall(false);
  // 2.5 m before the opening: the top beam meets the room's ceiling, the
  // hall's is seen only lower down in the columns through the opening.
  world.start = {3.8, 4.0, 0.0};
  hw::sim::Simulator sim(world, hw::sim::SimOptions{}, 1);
  const SegmentedScan r = segmenter().segment(sim.lastScan()->scan);
  // (The top beam also sees the lintel's underside, a third level at 2.6 m.)
  auto hasLevel = [&](double h) {
    for (double l : r.h_ceiling.levels)
      if (std::abs(l - h) < 0.05) return true;
    return false;
  };
  EXPECT_TRUE(hasLevel(3.0));
  EXPECT_TRUE(hasLevel(5.0));
  EXPECT_NEAR(r.h_ceiling.heightAt({3.0, 4.0}), 3.0, 0.05);
  EXPECT_NEAR(r.h_ceiling.heightAt({10.0, 4.0}), 5.0, 0.05);
  eval::SegmentationCounts c;
  c.add(*sim.lastScan(), r);
  EXPECT_GT(c.removalRecall(), 0.99);
  // The pillar in the hall stands in front of the hall's ceiling strip: with
  // that strip left in P_env it was taken for a wall behind a 0.3 m jump.
  ASSERT_GT(c.pillar_truth, 50);
  EXPECT_GT(c.pillarsKept(), 0.9);
}

TEST(CloudSegmenter, TrolleyUnderALintelIsNonArchitectural) {
  // A trolley in the doorway: in the top view it lies inside the dilated
  // polygon of the wall above the opening; along its beams it is not on that
  // wall (the beams between it and the lintel pass through the opening).
  const hw::sim::World w = roomAndHall(true);
  const eval::SegmentationCounts with = scoreAt(w, {3.0, 4.0, 0.0});
  ASSERT_GT(with.trolley_truth, 300);
  EXPECT_GT(with.trolleysKept(), 0.98);
  EXPECT_GT(with.wallRecall(), 0.9);
  // The column check is what does it: without it most of the trolley is wall.
  CloudSegmenterOptions o;
  o.wall_separator.wall_depth_margin = 0.0;
  hw::sim::World world = w;
  world.start = {3.0, 4.0, 0.0};
  hw::sim::Simulator sim(world, hw::sim::SimOptions{}, 1);
  eval::SegmentationCounts without;
  without.add(*sim.lastScan(), CloudSegmenter(o).segment(sim.lastScan()->scan));
  EXPECT_LT(without.trolleysKept(), 0.9);
}

TEST(CloudSegmenter, TrolleyDeckRightInFrontIsNotFloor) {
  // The deck (0.10-0.15 m) of a trolley 1 m ahead fills the lowest beams like
  // floor after a step, but is far smaller than a step onto another floor.
  const hw::sim::World w = roomWith([](hw::sim::World& room) { room.trolleys.push_back({{5.3, 4.0, M_PI / 2}}); });
  const eval::SegmentationCounts c = scoreAt(w, {4.0, 4.0, 0.0});
  ASSERT_GT(c.trolley_truth, 300);
  EXPECT_GT(c.trolleysKept(), 0.98);
}

TEST(CloudSegmenter, KdTreeAndRasterMembershipAgree) {
  const hw::sim::World w = hw::sim::loadWorld("gen:office?seed=4&trolleys=3");
  hw::sim::Simulator sim(w, hw::sim::SimOptions{}, 1);
  CloudSegmenterOptions o;
  const SegmentedScan raster = CloudSegmenter(o).segment(sim.lastScan()->scan);
  o.kdtree_membership = true;
  const SegmentedScan kd = CloudSegmenter(o).segment(sim.lastScan()->scan);
  ASSERT_EQ(raster.env.size(), kd.env.size());
  long agree = 0;
  for (size_t i = 0; i < raster.label.size(); ++i) agree += raster.label[i] == kd.label[i];
  EXPECT_GT(static_cast<double>(agree) / raster.label.size(), 0.99);
  EXPECT_FALSE(kd.walls.empty());
}

TEST(CloudSegmenter, UnorganizedCloudsAreProjectedFirst) {
  const hw::sim::World w = roomWith([](hw::sim::World&) {});
  hw::sim::Simulator sim(w, hw::sim::SimOptions{}, 1);
  const Scan& organized = sim.lastScan()->scan;
  std::vector<Eigen::Vector3f> pts;
  for (size_t i = 0; i < organized.points.size(); ++i)
    if (organized.range[i] > 0) pts.push_back(organized.points[i]);
  std::shuffle(pts.begin(), pts.end(), std::mt19937(3));
  const Scan rebuilt = organizeCloud(pts, SpinningLidarModel{}, organized.sensor_pose, organized.sensor_height);
  long same = 0, n = 0;
  for (size_t i = 0; i < organized.points.size(); ++i) {
    if (organized.range[i] <= 0) continue;
    ++n;
    same += std::abs(rebuilt.range[i] - organized.range[i]) < 1e-4;
  }
  EXPECT_GT(static_cast<double>(same) / n, 0.99);
  const SegmentedScan a = segmenter().segment(organized), b = segmenter().segment(rebuilt);
  EXPECT_NEAR(static_cast<double>(b.walls.size()), static_cast<double>(a.walls.size()), 0.02 * a.walls.size());
}

// ---------------------------------------------------------------------------
// Bad input: defined results, never an exception.

TEST(CloudSegmenterBadInput, NanInfAndZeroPointsAreSkippedAndCounted) {
  const hw::sim::World w = roomWith([](hw::sim::World&) {});
  hw::sim::Simulator sim(w, hw::sim::SimOptions{}, 1);
  Scan s = sim.lastScan()->scan;
  s.points[100] = Eigen::Vector3f(std::nanf(""), 0, 0);
  s.points[200] = Eigen::Vector3f(INFINITY, 1, 1);
  s.range[300] = std::numeric_limits<float>::infinity();
  s.points[400] = Eigen::Vector3f::Zero();
  s.range[500] = -1.0f;
  SegmentedScan r;
  ASSERT_NO_THROW(r = segmenter().segment(s));
  EXPECT_EQ(r.invalid_points, 5);
  EXPECT_EQ(r.label[100], SegmentClass::kInvalid);
  EXPECT_FALSE(r.warnings.empty());
  EXPECT_FALSE(r.walls.empty());
}

TEST(CloudSegmenterBadInput, DegenerateScansGiveEmptySets) {
  Scan empty;
  SegmentedScan r;
  ASSERT_NO_THROW(r = segmenter().segment(empty));
  EXPECT_TRUE(r.env.empty());
  EXPECT_FALSE(r.warnings.empty());

  Scan one_row;
  one_row.rows = 1;
  one_row.cols = 8;
  one_row.points.assign(8, Eigen::Vector3f(1, 0, 0));
  one_row.range.assign(8, 1.0f);
  ASSERT_NO_THROW(r = segmenter().segment(one_row));
  EXPECT_TRUE(r.env.empty());
  EXPECT_FALSE(r.warnings.empty());

  Scan mismatched = one_row;
  mismatched.rows = 4;
  ASSERT_NO_THROW(r = segmenter().segment(mismatched));
  EXPECT_FALSE(r.warnings.empty());

  Scan equal;
  equal.rows = 16;
  equal.cols = 32;
  equal.points.assign(16 * 32, Eigen::Vector3f(2, 1, 0.5));
  equal.range.assign(16 * 32, static_cast<float>(Eigen::Vector3f(2, 1, 0.5).norm()));
  equal.sensor_height = 1.0;
  ASSERT_NO_THROW(r = segmenter().segment(equal));
  EXPECT_EQ(r.label.size(), 16u * 32u);
  // 512 copies of one point 0.5 m above the sensor: one flat "surface" seen
  // from below, so it is all ceiling at 1.5 m, nothing is left for P_env,
  // and the classes still partition the scan.
  EXPECT_EQ(r.invalid_points, 0);
  EXPECT_TRUE(std::all_of(r.label.begin(), r.label.end(), [](SegmentClass c) { return c == SegmentClass::kCeiling; }));
  EXPECT_TRUE(r.env.empty());
  EXPECT_TRUE(r.walls.empty());
  EXPECT_TRUE(r.wall_polygons.empty());
  ASSERT_EQ(r.h_ceiling.levels.size(), 1u);
  EXPECT_NEAR(r.h_ceiling.levels[0], 1.5, 1e-6);

  Scan nan_pose = equal;
  nan_pose.sensor_pose.x = std::nan("");
  ASSERT_NO_THROW(r = segmenter().segment(nan_pose));
  EXPECT_TRUE(r.env.empty());
  EXPECT_FALSE(r.warnings.empty());

  // A bogus sensor range and a stray return a million metres away: the
  // image and h_ceiling keep a bounded size, the scan is still segmented.
  hw::sim::World room = roomWith([](hw::sim::World&) {});
  hw::sim::Simulator room_sim(room, hw::sim::SimOptions{}, 1);
  Scan far = room_sim.lastScan()->scan;
  far.max_range = std::numeric_limits<double>::infinity();
  far.points[100] = Eigen::Vector3f(1e6f, 0.0f, 0.0f);
  far.range[100] = 1e6f;
  ASSERT_NO_THROW(r = segmenter().segment(far));
  EXPECT_FALSE(r.walls.empty());
  EXPECT_GT(r.h_ceiling.levels.size(), 0u);

  Scan all_nan = equal;
  for (auto& p : all_nan.points) p = Eigen::Vector3f::Constant(std::nanf(""));
  ASSERT_NO_THROW(r = segmenter().segment(all_nan));
  EXPECT_TRUE(r.env.empty());
}

TEST(CloudSegmenterOptions, InvalidOptionsAreRejected) {
  CloudSegmenterOptions o;
  o.wall_separator.lambda1 = 1.5;
  EXPECT_THROW(CloudSegmenter{o}, trolleybot::InputError);
}

// ---------------------------------------------------------------------------
// The segmentation's quality targets on a small fixed-seed set: 12 scans, one
// every 4 s, along the oracle route through each generated world (the full
// evaluation, `trolleybot eval segmentation`, is in docs/segmentation.md).

TEST(SegmentationQuality, FixedSeedRoutesMeetTheTargets) {
  eval::SegmentationEvalOptions o;
  o.worlds = {"office", "terminal"};
  o.scans_per_world = 12;
  o.scan_period = 4.0;
  o.seed = 1;
  const eval::SegmentationCounts c = eval::evaluateSegmentation(o, CloudSegmenterOptions{});
  EXPECT_EQ(c.scans, 24);
  ASSERT_GT(c.pillar_truth, 1000);
  ASSERT_GT(c.trolley_truth, 500);
  EXPECT_GE(c.removalPrecision(), 0.98);
  EXPECT_GE(c.removalRecall(), 0.99);
  EXPECT_GE(c.wallPrecision(), 0.95);
  EXPECT_GE(c.wallRecall(), 0.90);
  EXPECT_GE(c.pillarsKept(), 0.90);
  EXPECT_GE(c.trolleysKept(), 0.98);
}

}  // namespace
}  // namespace trolleybot::world_model
