// The segmenter's stages on analytic input, one at a time: Eq. 3's polar
// occluder scan on a synthetic layer profile, Alg. 1's cluster selection on
// synthetic clusters, and the range image of a hand-made scan.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "world_model/segmentation_stages.h"

namespace trolleybot::world_model::segmentation {
namespace {

constexpr float kNone = std::numeric_limits<float>::infinity();

/// A wall at `wall` m all around, as a 360-column polar profile.
std::vector<float> ring(float wall) { return std::vector<float>(360, wall); }

std::vector<uint8_t> occluders(const std::vector<float>& profile, const WallSeparatorOptions& ws = {}) {
  std::vector<uint8_t> drop(profile.size());
  markOccluders(profile, ws, &drop);
  return drop;
}

TEST(MarkOccluders, APillarInFrontOfAWallIsDroppedAndTheWallKept) {
  std::vector<float> p = ring(8.0f);
  // A pillar 3 m away, 6 columns wide (about 0.3 m at that range).
  for (int c = 100; c < 106; ++c) p[c] = 3.0f;
  const auto drop = occluders(p);
  for (int c = 100; c < 106; ++c) EXPECT_TRUE(drop[c]) << c;
  int dropped = 0;
  for (uint8_t d : drop) dropped += d;
  EXPECT_EQ(dropped, 6);
}

TEST(MarkOccluders, JumpsBelowDThreshAreNotOccluders) {
  std::vector<float> p = ring(8.0f);
  for (int c = 100; c < 106; ++c) p[c] = 7.2f;  // 0.8 m nearer: a wall recess, d_thresh is 1 m
  for (uint8_t d : occluders(p)) EXPECT_FALSE(d);
}

TEST(MarkOccluders, NestedOccludersAreBothDropped) {
  std::vector<float> p = ring(9.0f);
  // A cabinet about 1 m wide, a pillar 1.2 m in front of it (the whole
  // stretch, pillar included, stays within max_occluder_width).
  for (int c = 200; c < 210; ++c) p[c] = 6.0f;
  for (int c = 204; c < 207; ++c) p[c] = 4.8f;
  const auto drop = occluders(p);
  for (int c = 200; c < 210; ++c) EXPECT_TRUE(drop[c]) << c;
  EXPECT_FALSE(drop[199]);
  EXPECT_FALSE(drop[210]);
}

TEST(MarkOccluders, AStretchWiderThanMaxOccluderWidthIsAWall) {
  std::vector<float> p = ring(9.0f);
  for (int c = 0; c < 60; ++c) p[c] = 4.0f;  // 60° at 4 m: about 4 m wide
  for (uint8_t d : occluders(p)) EXPECT_FALSE(d);
  WallSeparatorOptions wide;
  wide.max_occluder_width = 10.0;
  const auto drop = occluders(p, wide);
  EXPECT_TRUE(drop[30]);
}

TEST(MarkOccluders, AnOccluderInFrontOfNothingIsFoundThroughTheGap) {
  std::vector<float> p(360, kNone);
  for (int c = 0; c < 180; ++c) p[c] = 8.0f;  // a wall on one side only
  for (int c = 60; c < 64; ++c) p[c] = 2.0f;
  for (int c = 250; c < 254; ++c) p[c] = 2.0f;  // a pillar with no wall behind it
  const auto drop = occluders(p);
  EXPECT_TRUE(drop[61]);
  EXPECT_TRUE(drop[251]);
  EXPECT_FALSE(drop[10]);
}

TEST(MarkOccluders, TooFewPointsDropNothing) {
  std::vector<float> p(360, kNone);
  p[3] = 2.0f;
  p[4] = 8.0f;
  for (uint8_t d : occluders(p)) EXPECT_FALSE(d);
}

Clusters clusters(std::vector<int> size, std::vector<double> mean_z, std::vector<bool> seeded) {
  Clusters c;
  c.size = size;
  c.seeded = seeded;
  for (size_t k = 0; k < size.size(); ++k) c.sum_z.push_back(mean_z[k] * size[k]);
  return c;
}

TEST(KeepClusters, TheMainFloorAndLargeStepsStayATrolleyDeckDoesNot) {
  GroundCeilingOptions o;
  // 0: main floor; 1: another edge-seeded patch at the same level; 2: a small
  // edge-seeded patch 0.15 m up (a trolley deck in the lowest rows); 3: a
  // large step 0.15 m up; 4: an unseeded patch at floor level; 5: noise.
  const Clusters c = clusters({20000, 600, 400, 5000, 50, 2}, {0.0, 0.01, 0.15, 0.15, 0.02, 0.0},
                              {true, true, true, true, false, false});
  const std::vector<bool> keep = keepClusters(c, o, true);
  EXPECT_TRUE(keep[0]);
  EXPECT_TRUE(keep[1]);
  EXPECT_FALSE(keep[2]);
  EXPECT_TRUE(keep[3]);
  EXPECT_TRUE(keep[4]);
  EXPECT_FALSE(keep[5]);
}

TEST(KeepClusters, CeilingsMayHaveSeveralLevels) {
  GroundCeilingOptions o;
  const Clusters c = clusters({8000, 3000, 200}, {3.0, 5.0, 2.6}, {true, true, false});
  const std::vector<bool> keep = keepClusters(c, o, false);
  EXPECT_TRUE(keep[0]);
  EXPECT_TRUE(keep[1]);
  EXPECT_EQ(keep[2], 200 >= o.min_cluster_points);
}

TEST(KeepClusters, NoEdgeSeededClusterKeepsNothing) {
  const Clusters c = clusters({5000}, {0.0}, {false});
  EXPECT_FALSE(keepClusters(c, GroundCeilingOptions{}, true)[0]);
}

TEST(FillRangeImage, MapFrameCoordinatesDistancesAndInvalidReturns) {
  Scan scan;
  scan.rows = 2;
  scan.cols = 2;
  scan.sensor_pose = {1.0, 2.0, M_PI / 2};
  scan.sensor_height = 0.5;
  const float nan = std::nanf("");
  scan.points = {{3, 4, 0}, {nan, 0, 0}, {nan, nan, nan}, {1, 0, -0.5}};
  scan.range = {5.0f, 1.0f, 0.0f, std::sqrt(1.25f)};
  RangeImage im;
  SegmentedScan out;
  float farthest = 0.0f;
  EXPECT_EQ(fillRangeImage(scan, &im, &out, &farthest), 2);
  EXPECT_EQ(out.invalid_points, 1);  // the NaN point with a range; NaN with range 0 is "no return"
  EXPECT_FLOAT_EQ(farthest, 5.0f);
  // Yaw 90°: sensor x is map y.
  EXPECT_NEAR(im.x[0], 1.0 - 4.0, 1e-6);
  EXPECT_NEAR(im.y[0], 2.0 + 3.0, 1e-6);
  EXPECT_NEAR(im.z[0], 0.5, 1e-6);
  EXPECT_NEAR(im.z[3], 0.0, 1e-6);
  EXPECT_FLOAT_EQ(im.d[3], 1.0f);
  EXPECT_FALSE(im.valid[1]);
  EXPECT_FALSE(im.valid[2]);
}

}  // namespace
}  // namespace trolleybot::world_model::segmentation
