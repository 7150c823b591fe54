// Object proposals (paper Sec. III-C, Eq. 4) on the simulator's scans: a
// trolley is one proposal, furniture and pillars are obstacles, bad input
// gives an empty result, and along a fixed-seed route the proposals are
// trolleys and most trolleys seen from up to 4 m are proposed.

#include "world_model/object_proposals.h"

#include <gtest/gtest.h>

#include <cstdio>

#include "common/errors.h"
#include "hw/sim/simulator.h"
#include "hw/sim/sweep.h"
#include "hw/sim/world_io.h"
#include "test_rooms.h"

namespace trolleybot::world_model {
namespace {

using hw::sim::PointClass;

hw::sim::World room() { return testing::walledRoom(); }

ObjectExtraction extractAt(hw::sim::World w, const Pose2& pose) {
  w.start = pose;
  hw::sim::Simulator sim(w, hw::sim::SimOptions{}, 1);
  const Scan& scan = sim.lastScan()->scan;
  const SegmentedScan seg = CloudSegmenter(CloudSegmenterOptions{}).segment(scan);
  return ObjectProposalExtractor(ObjectProposalOptions{}).extract(scan, seg);
}

TEST(ObjectProposals, ATrolleyIsOneProposalAtItsCentre) {
  hw::sim::World w = room();
  w.trolleys.push_back({{6.0, 4.5, 0.4}});
  const ObjectExtraction x = extractAt(w, {3.0, 4.0, 0.0});
  ASSERT_EQ(x.proposals.size(), 1u);
  const ShapeFeatures& f = x.proposals[0].shape;
  EXPECT_LT((f.centroid.head<2>() - Vec2(6.0, 4.5)).norm(), 0.3);
  EXPECT_TRUE(isProposal(f, ObjectProposalOptions{}));
  EXPECT_GT(f.points, 150);
}

TEST(ObjectProposals, FurnitureAndPillarsAreObstacles) {
  hw::sim::World w = room();
  // A desk (1.6 x 0.8 m, 0.75 m high), a cabinet (0.5 x 0.4 m, 1.9 m high)
  // and a pillar: too large, too tall and thin, too round-and-tall.
  w.solids.push_back(hw::sim::Prism::box({6.5, 2.0}, {1.6, 0.8}, 0.0, 0.0, 0.75, PointClass::kObstacle));
  w.solids.push_back(hw::sim::Prism::box({6.5, 6.0}, {0.5, 0.4}, 0.0, 0.0, 1.9, PointClass::kObstacle));
  w.solids.push_back(hw::sim::Prism::cylinder({8.0, 4.0}, 0.3, 0.0, hw::sim::kToCeiling, PointClass::kPillar));
  const ObjectExtraction x = extractAt(w, {3.0, 4.0, 0.0});
  EXPECT_TRUE(x.proposals.empty());
  EXPECT_GE(x.obstacles.size(), 3u);
  // The desk's footprint is its top seen from above: about 1.3 m².
  double largest = 0.0;
  for (const auto& o : x.obstacles) largest = std::max(largest, o.shape.area);
  EXPECT_GT(largest, 0.8);
}

TEST(ObjectProposals, ShapeFeaturesOfABoxOfPoints) {
  // Points on the surface of a 0.6 x 0.8 x 1.0 m box: hull area 0.48 m²,
  // volume 0.48 m³, inertia eigenvalues of a box (m/12·(b²+c²) ...).
  std::vector<Eigen::Vector3d> pts;
  for (double x = 0.0; x <= 0.6001; x += 0.05)
    for (double y = 0.0; y <= 0.8001; y += 0.05)
      for (double z : {0.0, 1.0}) pts.push_back({x, y, z});
  for (double x = 0.0; x <= 0.6001; x += 0.05)
    for (double z = 0.0; z <= 1.0001; z += 0.05)
      for (double y : {0.0, 0.8}) pts.push_back({x, y, z});
  for (double y = 0.0; y <= 0.8001; y += 0.05)
    for (double z = 0.0; z <= 1.0001; z += 0.05)
      for (double x : {0.0, 0.6}) pts.push_back({x, y, z});
  const ShapeFeatures f = shapeOf(pts);
  EXPECT_NEAR(f.area, 0.48, 1e-3);
  EXPECT_NEAR(f.volume, 0.48, 1e-3);
  EXPECT_NEAR(f.centroid.x(), 0.3, 1e-6);
  EXPECT_NEAR(f.centroid.z(), 0.5, 1e-6);
  // Inertia of a hollow box (uniform area density) with half sizes
  // (hx, hy, hz): second moments over its six faces; I_xx = S_yy + S_zz ...
  const double hx = 0.3, hy = 0.4, hz = 0.5;
  const double sxx = 2 * (2 * hy) * (2.0 / 3) * std::pow(hx, 3) + 2 * (2 * hz) * (2.0 / 3) * std::pow(hx, 3) +
                     2 * (4 * hy * hz) * hx * hx;
  const double syy = 2 * (2 * hx) * (2.0 / 3) * std::pow(hy, 3) + 2 * (2 * hz) * (2.0 / 3) * std::pow(hy, 3) +
                     2 * (4 * hx * hz) * hy * hy;
  const double szz = 2 * (2 * hx) * (2.0 / 3) * std::pow(hz, 3) + 2 * (2 * hy) * (2.0 / 3) * std::pow(hz, 3) +
                     2 * (4 * hx * hy) * hz * hz;
  std::vector<double> inertia{syy + szz, sxx + szz, sxx + syy};
  std::sort(inertia.begin(), inertia.end());
  // 1.1755 and 1.2695; the 5 cm sampling (edges counted twice) is within 0.3 %.
  EXPECT_NEAR(f.i1, inertia[2] / inertia[1], 0.01);
  EXPECT_NEAR(f.i2, inertia[1] / inertia[0], 0.01);
  // Flat input: no volume, and an infinite ratio is not a proposal.
  std::vector<Eigen::Vector3d> flat;
  for (double x = 0.0; x < 0.7; x += 0.1)
    for (double y = 0.0; y < 0.7; y += 0.1) flat.push_back({x, y, 0.5});
  const ShapeFeatures g = shapeOf(flat);
  EXPECT_EQ(g.volume, 0.0);
  EXPECT_FALSE(isProposal(g, ObjectProposalOptions{}));
  EXPECT_EQ(shapeOf({}).points, 0);
}

TEST(ProposalTracker, ProposalsAreTrackedAcrossScansWithTheCamerasVerdict) {
  hw::sim::World w = room();
  w.trolleys.push_back({{6.0, 2.5, 0.4}});
  w.trolleys.push_back({{6.0, 5.5, -0.3}});
  w.start = {3.0, 4.0, 0.0};
  w.fitBounds(0.5);
  hw::sim::Simulator sim(w, hw::sim::SimOptions{}, 1);
  const CloudSegmenter seg(CloudSegmenterOptions{});
  const ObjectProposalExtractor ex{ObjectProposalOptions{}};
  ProposalTracker tracker;
  // Three scans while driving past: the same two tracks each time.
  for (double x : {3.0, 3.4, 3.8}) {
    sim.stepTo({x, 4.0, 0.0});
    const Scan& scan = sim.lastScan()->scan;
    const std::vector<int> ids = tracker.update(ex.extract(scan, seg.segment(scan)), scan.stamp);
    EXPECT_EQ(ids.size(), 2u);
  }
  ASSERT_EQ(tracker.tracks().size(), 2u);
  for (const TrackedProposal& t : tracker.tracks()) {
    EXPECT_EQ(t.sightings, 3);
    EXPECT_EQ(t.state, ProposalState::kNew);
    const double d = std::min((t.centroid - Vec2(6.0, 2.5)).norm(), (t.centroid - Vec2(6.0, 5.5)).norm());
    EXPECT_LT(d, 0.3);
  }
  // The camera rejects one and confirms the other: nothing is pending, and a
  // fourth scan does not bring either back as new.
  const int a = tracker.tracks()[0].id, b = tracker.tracks()[1].id;
  EXPECT_TRUE(tracker.judge(a, false));
  EXPECT_TRUE(tracker.judge(b, true));
  EXPECT_FALSE(tracker.judge(99, true));
  sim.stepTo({4.0, 4.0, 0.0});
  tracker.update(ex.extract(sim.lastScan()->scan, seg.segment(sim.lastScan()->scan)), 1.0);
  EXPECT_EQ(tracker.tracks().size(), 2u);
  EXPECT_TRUE(tracker.pending().empty());
  EXPECT_TRUE(tracker.remove(b));
  EXPECT_FALSE(tracker.remove(b));
  EXPECT_EQ(tracker.tracks().size(), 1u);
  EXPECT_STREQ(toString(tracker.tracks()[0].state), "rejected");
  EXPECT_THROW(ProposalTracker{0.0}, InputError);
}

TEST(ObjectProposalsBadInput, MismatchedOrEmptyInputGivesNothing) {
  const ObjectProposalExtractor ex{ObjectProposalOptions{}};
  Scan scan;
  SegmentedScan seg;
  EXPECT_TRUE(ex.extract(scan, seg).obstacles.empty());
  scan.rows = 2;
  scan.cols = 2;
  scan.points.assign(4, Eigen::Vector3f(1, 0, 0));
  scan.range.assign(4, 1.0f);
  seg.non_arch = {0, 1, 2, 3};  // labels missing: sizes do not match
  EXPECT_TRUE(ex.extract(scan, seg).obstacles.empty());
  // A stray return 100 km away does not cost the scan its objects.
  hw::sim::World w = room();
  w.trolleys.push_back({{6.0, 4.5, 0.4}});
  w.start = {3.0, 4.0, 0.0};
  w.fitBounds(0.5);
  hw::sim::Simulator sim(w, hw::sim::SimOptions{}, 1);
  Scan far = sim.lastScan()->scan;
  SegmentedScan far_seg = CloudSegmenter(CloudSegmenterOptions{}).segment(far);
  ASSERT_FALSE(far_seg.non_arch.empty());
  const int stray = far_seg.non_arch.front();
  far.points[stray] = Eigen::Vector3f(1e5f, 0.0f, 0.0f);
  EXPECT_EQ(ex.extract(far, far_seg).proposals.size(), 1u);
  ObjectProposalOptions bad;
  bad.cluster_gap = -1.0;
  EXPECT_THROW(ObjectProposalExtractor{bad}, InputError);
}

TEST(ObjectProposals, FixedSeedRoutesProposeTrolleysOnly) {
  // One scan every 2 s along the oracle routes (office: the whole route;
  // terminal: 90 scans). A trolley counts as seen when at least 150 of its
  // points are in the scan and it is within 4 m.
  long seen = 0, found = 0, proposals = 0, correct = 0;
  for (const char* spec : {"gen:office?seed=1&trolleys=6", "gen:terminal?seed=1&trolleys=10"}) {
    const hw::sim::World w = hw::sim::loadWorld(spec);
    hw::sim::Simulator sim(w, hw::sim::SimOptions{}, 1);
    const CloudSegmenter seg(CloudSegmenterOptions{});
    const ObjectProposalExtractor ex{ObjectProposalOptions{}};
    int scans = 0;
    auto take = [&](const hw::sim::Simulator& s) {
      ++scans;
      const auto& truth = *s.lastScan();
      const ObjectExtraction x = ex.extract(truth.scan, seg.segment(truth.scan));
      auto nearTrolley = [&](const Vec2& c) {
        for (const auto& t : s.trolleys())
          if ((t.pose.position() - c).norm() < 0.5) return true;
        return false;
      };
      for (const auto& p : x.proposals) {
        ++proposals;
        correct += nearTrolley(p.shape.centroid.head<2>());
      }
      std::vector<int> points(s.trolleys().size(), 0);
      for (size_t i = 0; i < truth.labels.size(); ++i) {
        if (truth.labels[i] != PointClass::kTrolley) continue;
        const Vec2 m = mapPoint(truth.scan, static_cast<int>(i)).head<2>();
        for (size_t t = 0; t < s.trolleys().size(); ++t)
          if ((s.trolleys()[t].pose.position() - m).norm() < 0.7) ++points[t];
      }
      for (size_t t = 0; t < s.trolleys().size(); ++t) {
        const Vec2 c = s.trolleys()[t].pose.position();
        if (points[t] < 150 || (c - truth.scan.sensor_pose.position()).norm() > 4.0) continue;
        ++seen;
        bool hit = false;
        for (const auto& p : x.proposals) hit |= (p.shape.centroid.head<2>() - c).norm() < 0.5;
        found += hit;
      }
    };
    hw::sim::runCoverageSweep(sim, 4000.0, 0.99, take, 2.0, [&](const hw::sim::Simulator&) { return scans < 90; });
  }
  std::printf("trolley views proposed: %ld of %ld; proposals that are trolleys: %ld of %ld\n", found, seen, correct,
              proposals);
  // Measured: 11 of 15 views proposed, 14 of 14 proposals trolleys (the
  // routes since the coverage takes the LiDAR's own rays, 2026-12-17; on
  // the routes before, with 60 terminal scans: 14 of 16 and 21 of 21; the
  // misses: a footprint just above 0.5 m² with stray points of a
  // neighbour, a partial view).
  ASSERT_GT(seen, 10);
  EXPECT_GE(static_cast<double>(found) / seen, 0.65);
  ASSERT_GT(proposals, 10);
  EXPECT_GE(static_cast<double>(correct) / proposals, 0.95);
}

}  // namespace
}  // namespace trolleybot::world_model
