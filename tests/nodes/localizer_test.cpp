// Scan-to-map matching (world_model::ScanMatcher) and the executive's
// correction against the odometry's drift (nodes::Localizer).

#include "nodes/localizer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "nodes/journal.h"
#include "tests/support/mission_fixture.h"

namespace trolleybot::nodes {
namespace {

using testsupport::MissionFixture;
using testsupport::twoRooms;

/// A mapped room and a fresh scan from the robot's true place.
struct Mapped {
  MissionFixture f;
  Scan scan;
  explicit Mapped(const hw::sim::World& w) : f(w) {
    f.look(2.0);
    f.sim.command({0.0, 0.0});
    for (int i = 0; i < 4; ++i) f.sim.step();
    std::optional<Scan> s;
    while (!s) {
      f.sim.step();
      s = f.sim.pollScan();
    }
    scan = *s;
  }
};

TEST(ScanMatcher, RecoversAnOffsetPoseAndStaysPutAtTheTrueOne) {
  Mapped m(twoRooms(12.0, 6.0, 1.0, Pose2{2.0, 2.0, 0.3}));
  world_model::ScanMatcher matcher;
  matcher.setMap(m.f.ctx.mapper.map().walls);
  const Pose2 truth = m.scan.sensor_pose;
  const world_model::ScanMatch at = matcher.match(m.scan, truth);
  ASSERT_TRUE(at.ok) << at.why;
  EXPECT_LT((at.pose.position() - truth.position()).norm(), 0.05);
  // Within what the localizer leaves alone (min_offset, min_offset_deg): a
  // perfect odometry is not corrected.
  const world_model::LocalizationOptions defaults;
  EXPECT_LT((at.pose.position() - truth.position()).norm(), defaults.min_offset);
  EXPECT_LT(std::abs(wrapAngle(at.pose.yaw - truth.yaw)), defaults.min_offset_deg * M_PI / 180);
  for (const Pose2& off : {Pose2{0.15, -0.1, 0.02}, Pose2{-0.2, 0.05, -0.025}, Pose2{0.0, 0.2, 0.0}}) {
    const Pose2 guess{truth.x + off.x, truth.y + off.y, truth.yaw + off.yaw};
    const world_model::ScanMatch r = matcher.match(m.scan, guess);
    ASSERT_TRUE(r.ok) << r.why;
    EXPECT_GT(r.score, r.guess_score);
    // The same place whatever the guess (the match's own bias in this room is the same each time).
    EXPECT_LT((r.pose.position() - at.pose.position()).norm(), 0.02);
    EXPECT_LT(std::abs(wrapAngle(r.pose.yaw - at.pose.yaw)), 0.2 * M_PI / 180);
    EXPECT_LT((r.pose.position() - truth.position()).norm(), 0.06) << off.x << ", " << off.y;
    EXPECT_LT(std::abs(wrapAngle(r.pose.yaw - truth.yaw)), defaults.min_offset_deg * M_PI / 180) << off.yaw;
  }
}

TEST(NdtMap, AFitPullsASmallOffsetBackAndLeavesTheTruthAlone) {
  Mapped m(twoRooms(12.0, 6.0, 1.0, Pose2{2.0, 2.0, 0.3}));
  const Pose2 truth = m.scan.sensor_pose;
  world_model::ScanMatcher matcher;
  matcher.setMap(m.f.ctx.mapper.map().walls, truth.position(), 14.0);
  // The walls layer's own best fit of this scan is off in heading: its
  // cells are where the rays that graze a wall left them.
  const world_model::ScanMatch layer = matcher.match(m.scan, truth);
  ASSERT_TRUE(layer.ok) << layer.why;
  // The distributions of the returns that lie on the layer's walls.
  const std::vector<Vec2> returns = matcher.wallReturns(m.scan);
  ASSERT_GT(returns.size(), 300u);
  std::vector<Vec2> on_walls;
  const double c = std::cos(truth.yaw), s = std::sin(truth.yaw);
  for (const Vec2& q : returns) {
    const Vec2 p(truth.x + c * q.x() - s * q.y(), truth.y + s * q.x() + c * q.y());
    if (matcher.wallDistance(p) <= 0.1) on_walls.push_back(p);
  }
  EXPECT_GT(on_walls.size(), returns.size() * 8 / 10);
  world_model::NdtMap ndt;
  ndt.insert(on_walls);
  const world_model::NdtFit at = ndt.fit(returns, truth);
  ASSERT_TRUE(at.ok) << at.why;
  EXPECT_TRUE(at.constrained_x && at.constrained_y);
  EXPECT_GT(at.inliers, 0.8);
  EXPECT_LT((at.pose.position() - truth.position()).norm(), 0.01);
  EXPECT_LT(std::abs(wrapAngle(at.pose.yaw - truth.yaw)), 0.1 * M_PI / 180)
      << "the layer's fit: " << wrapAngle(layer.pose.yaw - truth.yaw) * 180 / M_PI << " deg";
  for (const Pose2& off : {Pose2{0.04, -0.03, 0.008}, Pose2{-0.03, 0.04, -0.01}, Pose2{0.0, 0.06, 0.0}}) {
    const world_model::NdtFit r = ndt.fit(returns, {truth.x + off.x, truth.y + off.y, truth.yaw + off.yaw});
    ASSERT_TRUE(r.ok) << r.why;
    EXPECT_LT((r.pose.position() - truth.position()).norm(), 0.01) << off.x << ", " << off.y;
    EXPECT_LT(std::abs(wrapAngle(r.pose.yaw - truth.yaw)), 0.1 * M_PI / 180) << off.yaw;
  }
  // The same map, saved and loaded, fits the same.
  ArchiveWriter w("test", 1);
  ndt.save(w);
  ArchiveReader rd(w.finish(), "ndt.bin", "test", 1);
  world_model::NdtMap loaded;
  loaded.load(rd);
  EXPECT_EQ(loaded.cells(), ndt.cells());
  const world_model::NdtFit again = loaded.fit(returns, {truth.x + 0.04, truth.y - 0.03, truth.yaw + 0.008});
  EXPECT_DOUBLE_EQ(again.pose.x, ndt.fit(returns, {truth.x + 0.04, truth.y - 0.03, truth.yaw + 0.008}).pose.x);
}

TEST(ScanMatcher, AScanOfSomewhereElseIsRefused) {
  Mapped m(twoRooms(12.0, 6.0, 1.0, Pose2{2.0, 2.0, 0.3}));
  world_model::ScanMatcher matcher;
  matcher.setMap(m.f.ctx.mapper.map().walls);
  // The same scan 2.5 m and 40° away: nothing it sees lies on the map's walls there.
  const Pose2 far{m.scan.sensor_pose.x + 1.5, m.scan.sensor_pose.y + 1.0, m.scan.sensor_pose.yaw + 0.7};
  const world_model::ScanMatch r = matcher.match(m.scan, far);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.why.find("walls"), std::string::npos) << r.why;
  world_model::ScanMatcher empty;
  EXPECT_FALSE(empty.match(m.scan, m.scan.sensor_pose).ok);
}

TEST(ScanMatcher, AlongACorridorOnlyTheCrossDirectionIsCorrected) {
  // A 30 m x 2.4 m corridor: featureless along x within the LiDAR's range.
  hw::sim::World w = testsupport::oneRoom({}, 30.0, 2.4, Pose2{15.0, 1.2, 0.0});
  Mapped m(w);
  world_model::ScanMatcher matcher;
  matcher.setMap(m.f.ctx.mapper.map().walls);
  const Pose2 truth = m.scan.sensor_pose;
  const world_model::ScanMatch r = matcher.match(m.scan, {truth.x + 0.2, truth.y + 0.15, truth.yaw});
  ASSERT_TRUE(r.ok) << r.why;
  EXPECT_FALSE(r.constrained_x) << "nothing along the corridor says where along it";
  EXPECT_TRUE(r.constrained_y);
  EXPECT_NEAR(r.pose.x, truth.x + 0.2, 0.01) << "the unconstrained direction is left as the guess";
  EXPECT_NEAR(r.pose.y, truth.y, 0.05);
}

/// The mission's pose error [m] at the end of a find-and-fetch mission in
/// a 16 m x 6 m two-room world whose odometry jumps 0.2 m and 1.5° at 25 s
/// (a LiDAR-inertial odometry's relocalisation), once the room it is in is
/// mapped, with the localizer on or off; the trolleys delivered in *collected.
/// `distance` and `yaw` [°] change the jump; `realign_jump` the
/// localizer's option of that name (negative: its default).
double jumpingMission(bool localize, int* collected, std::string* events, double distance = 0.2, double yaw = 1.5,
                      double realign_jump = -1.0, nodes::Localizer::Stats* stats = nullptr) {
  hw::sim::FaultOptions faults;
  faults.jump_time = 25.0;
  faults.jump_distance = distance;
  faults.jump_yaw = yaw;
  world_model::WorldModelOptions wm;
  wm.localization.enabled = localize;
  if (realign_jump >= 0.0) wm.localization.realign_jump = realign_jump;
  hw::sim::World w = twoRooms(16.0, 6.0, 1.2);
  w.trolleys.push_back({{12.5, 3.0, 0.0}});
  MissionFixture f(w, skills::SkillsOptions{}, 2, true, wm, faults);
  f.runFile(std::string(TROLLEYBOT_SOURCE_DIR) + "/trees/find_and_fetch.xml", 600.0);
  *collected = f.sim.collectedCount();
  *events = f.eventsText();
  if (stats) *stats = f.ctx.localizer.stats();
  EXPECT_TRUE(f.sim.faultCounts().jumped);
  EXPECT_GT((f.sim.pose().position() - f.sim.baseState().pose.position()).norm(), 0.15) << "the odometry is off";
  if (localize && distance < 0.5) {
    // The tracking takes the jump whole (two agreeing fits beyond a scan's
    // drift), or the correlative search does once the tracking lost it.
    EXPECT_GT(f.ctx.localizer.stats().jumps + f.ctx.localizer.stats().applied, 0)
        << f.ctx.localizer.stats().matches << " matches, " << f.ctx.localizer.stats().accepted << " accepted; "
        << f.ctx.localizer.stats().tracked << " tracked, " << f.ctx.localizer.stats().track_applied << " applied, lost "
        << f.ctx.localizer.stats().track_lost << " times, " << f.ctx.localizer.stats().jumps << " jumps; "
        << f.ctx.localizer.stats().last_rejection;
  }
  return (f.ctx.localizer.correct(f.sim.pose()).position() - f.sim.baseState().pose.position()).norm();
}

TEST(Localizer, AnOdometryJumpIsCorrectedByMatchingScansToTheMap) {
  int with = 0, without = 0;
  std::string events_with, events_without;
  const double on = jumpingMission(true, &with, &events_with);
  const double off = jumpingMission(false, &without, &events_without);
  EXPECT_LT(on, 0.1) << events_with;
  EXPECT_LT(on, 0.5 * off) << "off: " << off << " m";
  // A jump within the tracking's reach is the tracking's: no re-alignment.
  EXPECT_EQ(events_with.find("the odometry jumped"), std::string::npos) << events_with;
  EXPECT_EQ(with, 1) << events_with;
}

// A jump beyond the tracking's reach (4 m and 30°: a relocalisation gone
// wrong) is taken for what it is, not believed: the robot holds while its
// scans are re-aligned with the map around the pose of the period before,
// as after a restart. Office seed 1 with an 8 m jump at 300 s (stop 54)
// shows what believing it did: the pose put the robot outside the
// building, and the mission ended "complete" 2 s later with one trolley of
// four and 92 % of the floor (docs/RELIABILITY.md, section "Stop 54").
TEST(Localizer, AnOdometryJumpBeyondTheTrackingsReachIsReAlignedAsAfterARestart) {
  int collected = 0;
  std::string events;
  nodes::Localizer::Stats st;
  const double error = jumpingMission(true, &collected, &events, 4.0, 30.0, -1.0, &st);
  const size_t at = events.find("the odometry jumped ");
  ASSERT_NE(at, std::string::npos) << events;
  EXPECT_NEAR(std::stod(events.substr(at + 20)), 4.0, 0.1) << events;  // less what the base drove in the period
  EXPECT_NE(events.find("30.0° in one control period", at), std::string::npos) << events;
  EXPECT_EQ(st.realign, "done") << events;
  EXPECT_NE(events.find("re-aligned after the odometry's jump in"), std::string::npos) << events;
  EXPECT_LT(error, 0.15) << events;
  EXPECT_EQ(collected, 1) << events;
}

// A LiDAR-inertial odometry's drift, twice the rates so that a
// short mission shows it: 2 % of the distance and 1°/min. The tracker fits
// every scan to its wall distributions and takes the drift out before the
// scan is mapped, so the map is built in the true frame.
TEST(Localizer, ADriftingOdometryIsHeldToTheMapScanByScan) {
  hw::sim::FaultOptions faults;
  faults.odometry_drift = 0.02;
  faults.yaw_drift = 1.0;
  world_model::WorldModelOptions wm;
  wm.localization.enabled = true;
  hw::sim::World w = twoRooms(16.0, 6.0, 1.2);
  w.trolleys.push_back({{12.5, 3.0, 0.0}});
  MissionFixture f(w, skills::SkillsOptions{}, 2, true, wm, faults);
  f.runFile(std::string(TROLLEYBOT_SOURCE_DIR) + "/trees/find_and_fetch.xml", 600.0);
  const Pose2 truth = f.sim.baseState().pose, odom = f.sim.pose(), held = f.ctx.localizer.correct(odom);
  const double odom_error = (odom.position() - truth.position()).norm();
  const double error = (held.position() - truth.position()).norm();
  const Localizer::Stats& st = f.ctx.localizer.stats();
  EXPECT_GT(odom_error, 0.2) << "the odometry has drifted";
  EXPECT_LT(error, 0.05) << "odometry " << odom_error << " m; " << st.tracked << " tracked, " << st.track_applied
                         << " applied; " << st.last_rejection;
  EXPECT_LT(std::abs(wrapAngle(held.yaw - truth.yaw)), 0.5 * M_PI / 180);
  EXPECT_GT(st.track_applied, st.tracked * 9 / 10) << "nearly every scan's fit is taken";
  EXPECT_EQ(f.sim.collectedCount(), 1) << f.eventsText();
}

TEST(Localizer, ACorrectionRoundTripsThroughTheJournal) {
  world_model::LocalizationOptions o;
  o.enabled = true;
  Localizer a(o);
  Mapped m(twoRooms(12.0, 6.0, 1.0, Pose2{2.0, 2.0, 0.3}));
  // Scans whose odometry is 0.2 m and 1.5° off: matched every `every`-th, the correction grows towards it.
  Pose2 off = m.scan.sensor_pose;
  off.x += 0.2;
  off.yaw += 0.026;
  for (int i = 0; i < 40; ++i) {
    Scan s = m.scan;
    s.sensor_pose = off;
    a.observe(&s, m.f.ctx.mapper.map());
  }
  EXPECT_GT(a.stats().applied, 0);
  EXPECT_LT((a.correct(off).position() - m.scan.sensor_pose.position()).norm(), 0.1);
  ArchiveWriter w("mission", kMissionStateVersion);
  a.save(w);
  Localizer b(o);
  ArchiveReader r(w.finish(), "mission.bin", "mission", kMissionStateVersion);
  b.load(r);
  r.end();
  EXPECT_EQ(b.correction().x, a.correction().x);
  EXPECT_EQ(b.correction().yaw, a.correction().yaw);
  EXPECT_EQ(b.stats().applied, a.stats().applied);
}

// After a restart the odometry reports the origin where the robot stands.
// The first scan, matched around the journal's pose, puts the robot back
// where it was when that pose is within realign_xy / realign_yaw_deg of
// the truth, with matching off; from 3 m away it cannot, says so, and keeps
// the scans out of the map (observe false) until it gives up.
TEST(Localizer, ARestartedOdometryIsReAlignedWithTheSavedMapOrSaysItCannot) {
  Mapped m(twoRooms(12.0, 6.0, 1.0, Pose2{2.0, 2.0, 0.3}));
  const world_model::HybridMap& map = m.f.ctx.mapper.map();
  const Pose2 truth = m.scan.sensor_pose;
  const Pose2 origin{0.0, 0.0, 0.0};
  world_model::LocalizationOptions o;
  ASSERT_FALSE(o.enabled);
  for (const Pose2& off : {Pose2{0.0, 0.0, 0.0}, Pose2{0.6, -0.4, 0.08}, Pose2{-0.3, 0.5, -0.15}}) {
    Localizer l(o);
    // The journal's pose: off by `off` from where the robot is.
    l.beginRealignment({truth.x + off.x, truth.y + off.y, truth.yaw + off.yaw}, origin);
    ASSERT_TRUE(l.realigning());
    Scan s = m.scan;
    s.sensor_pose = origin;  // the restarted odometry's
    EXPECT_TRUE(l.observe(&s, map)) << l.stats().last_rejection;
    EXPECT_FALSE(l.realigning());
    EXPECT_EQ(l.stats().realign, "done");
    EXPECT_LT((s.sensor_pose.position() - truth.position()).norm(), 0.06) << off.x << ", " << off.y;
    // Within what a match against the 0.1 m walls layer is off by (min_offset_deg).
    EXPECT_LT(std::abs(wrapAngle(s.sensor_pose.yaw - truth.yaw)), o.min_offset_deg * M_PI / 180) << off.yaw;
    EXPECT_LT((l.correct(origin).position() - truth.position()).norm(), 0.06);
  }
  o.realign_scans = 3;
  o.realign_global = false;  // the window alone: 3.4 m off is out of it
  // Three scans at the restarted odometry's origin, none of which may be mapped.
  auto threeScans = [&](Localizer& l) {
    for (int i = 0; i < 3; ++i) {
      Scan s = m.scan;
      s.sensor_pose = origin;
      EXPECT_FALSE(l.observe(&s, map)) << "scan " << i << ": its pose is not known, it must not be mapped";
    }
  };
  Localizer far(o);
  far.beginRealignment({truth.x + 3.0, truth.y + 1.5, truth.yaw}, origin);
  threeScans(far);
  EXPECT_FALSE(far.realigning());
  EXPECT_EQ(far.stats().realign, "failed");
  EXPECT_NE(far.realignFailure().find("cannot re-align the restarted odometry with the saved map within 3 scans"),
            std::string::npos)
      << far.realignFailure();
  // After an odometry jump the prior is good to a period's driving: the
  // same scans end the re-alignment keeping it, not failing.
  Localizer kept(o);
  const Pose2 prior{truth.x + 3.0, truth.y + 1.5, truth.yaw};
  kept.beginRealignment(prior, origin, /*keep_prior=*/true);
  threeScans(kept);
  EXPECT_FALSE(kept.realigning());
  EXPECT_EQ(kept.stats().realign, "kept");
  EXPECT_TRUE(kept.realignFailure().empty()) << kept.realignFailure();
  EXPECT_LT((kept.correct(origin).position() - prior.position()).norm(), 1e-9);
}

// A correlative correction larger than what the odometry can have drifted
// since the last fix is a wrong match (a hall of look-alike islands): here
// the odometry creeps 0.3 m while the robot stands still — below a jump's
// speed, far beyond 3 % of the distance — and the correction that would
// follow it is refused; with a budget that allows it, it is applied.
TEST(Localizer, ACorrectionBeyondWhatTheOdometryCanHaveDriftedIsRefused) {
  Mapped m(twoRooms(12.0, 6.0, 1.0, Pose2{2.0, 2.0, 0.3}));
  const world_model::HybridMap& map = m.f.ctx.mapper.map();
  for (const double max_drift : {0.03, 1.0}) {
    world_model::LocalizationOptions o;
    o.enabled = true;
    o.track = false;  // the correlative matches alone, every 5th scan
    o.max_drift = max_drift;
    Localizer l(o);
    Pose2 odom = m.scan.sensor_pose;
    double t = m.scan.stamp;
    auto feed = [&](int scans, double creep) {
      for (int i = 0; i < scans; ++i) {
        Scan s = m.scan;
        odom.x += creep;
        t += 0.1;
        s.stamp = t;
        s.sensor_pose = odom;
        l.observe(&s, map);
      }
    };
    feed(10, 0.0);  // at the truth: the first match fixes nothing (no offset)
    // A fix: a jump of 0.4 m (no base drives that in 0.1 s) taken by two
    // agreeing matches.
    odom.x += 0.4;
    feed(10, 0.0);
    ASSERT_EQ(l.stats().applied, 1) << l.stats().last_rejection;
    // Then a creep of 0.3 m at 0.2 m/s, standing still.
    feed(15, 0.02);
    feed(10, 0.0);
    const double error = (l.correct(odom).position() - m.scan.sensor_pose.position()).norm();
    if (max_drift < 0.5) {
      EXPECT_GT(l.stats().over_budget, 0);
      EXPECT_NE(l.stats().last_rejection.find("more than the odometry can have drifted"), std::string::npos)
          << l.stats().last_rejection;
      EXPECT_GT(error, 0.25) << "the creep stays uncorrected";
    } else {
      EXPECT_EQ(l.stats().over_budget, 0);
      EXPECT_LT(error, 0.1) << l.stats().last_rejection;
    }
  }
}

// A robot pushed far while the process was down: the window about the
// journal's pose does not hold it, the search of the whole map finds it —
// unless the building looks the same from elsewhere (a plain room, the same
// under a half turn), which is refused with both places named.
TEST(Localizer, ARobotPushedFarIsFoundInTheWholeMapUnlessTwoPlacesFit) {
  // twoRooms' west room is a square with a door in the middle of a side:
  // nearly the same under a half turn (the search says so, below). A wall
  // stub in its north-west corner makes it one of a kind.
  hw::sim::World w = twoRooms(12.0, 6.0, 1.0, Pose2{2.0, 2.0, 0.3});
  w.solids.push_back(hw::sim::Prism::wall({1.0, 6.0}, {1.0, 4.2}, 0.2));
  Mapped m(w);
  const world_model::HybridMap& map = m.f.ctx.mapper.map();
  const Pose2 truth = m.scan.sensor_pose;
  const Pose2 origin{0.0, 0.0, 0.0};
  world_model::LocalizationOptions o;
  o.realign_scans = 2;
  ASSERT_TRUE(o.realign_global);
  for (const Pose2& off : {Pose2{3.0, 1.5, 0.0}, Pose2{6.5, 1.0, 1.4}, Pose2{-1.0, 2.5, -2.5}}) {
    Localizer l(o);
    l.beginRealignment({truth.x + off.x, truth.y + off.y, truth.yaw + off.yaw}, origin);
    Scan s = m.scan;
    s.sensor_pose = origin;
    EXPECT_TRUE(l.observe(&s, map)) << l.stats().last_rejection;
    EXPECT_EQ(l.stats().realign, "done") << off.x << ", " << off.y;
    EXPECT_TRUE(l.stats().realign_global);
    EXPECT_LT((s.sensor_pose.position() - truth.position()).norm(), 0.06) << off.x << ", " << off.y;
    EXPECT_LT(std::abs(wrapAngle(s.sensor_pose.yaw - truth.yaw)), o.min_offset_deg * M_PI / 180) << off.yaw;
    EXPECT_LT(l.stats().realign_global_runner_up, o.realign_global_ratio * l.stats().realign_global_score);
  }
  // Without the stub: the robot at (2, 2) looks nearly as it would at (4, 4)
  // turned round.
  Mapped plain(twoRooms(12.0, 6.0, 1.0, Pose2{2.0, 2.0, 0.3}));
  Localizer l(o);
  const Pose2 t = plain.scan.sensor_pose;
  l.beginRealignment({t.x + 3.0, t.y + 1.0, t.yaw}, origin);
  for (int i = 0; i < 2; ++i) {
    Scan s = plain.scan;
    s.sensor_pose = origin;
    EXPECT_FALSE(l.observe(&s, plain.f.ctx.mapper.map()));
  }
  EXPECT_EQ(l.stats().realign, "failed");
  EXPECT_NE(l.realignFailure().find("two places fit as well"), std::string::npos) << l.realignFailure();
  EXPECT_GT(l.stats().realign_global_runner_up, o.realign_global_ratio * l.stats().realign_global_score);
}

TEST(ScanMatcher, TheWholeMapSearchFindsTheTruePoseAndPrunes) {
  // No guess at all, a coarse heading step (4°, the true heading 0.5 rad
  // between two steps): the true pose's cell, within a step's heading, and
  // far fewer lookups than every cell at every heading would take.
  Mapped m(twoRooms(6.0, 4.0, 1.0, Pose2{1.5, 1.5, 0.5}));
  world_model::ScanMatcher matcher;
  const OccupancyGrid2D& walls = m.f.ctx.mapper.map().walls;
  matcher.setMap(walls);
  const double step = 4.0 * M_PI / 180.0;
  const world_model::GlobalScanMatch g = matcher.matchGlobally(m.scan, step, 1.0);
  ASSERT_TRUE(g.ok) << g.why;
  const Pose2 truth = m.scan.sensor_pose;
  EXPECT_LT((g.best.position() - truth.position()).norm(), 0.15);
  EXPECT_LE(std::abs(wrapAngle(g.best.yaw - truth.yaw)), step);
  EXPECT_GE(g.score, g.runner_up_score);
  const int64_t exhaustive = static_cast<int64_t>(g.points) * walls.width * walls.height * 90;
  EXPECT_LT(g.evaluations, exhaustive / 10) << "branch and bound prunes";
  // Without walls there is nothing to find.
  world_model::ScanMatcher empty;
  EXPECT_FALSE(empty.matchGlobally(m.scan, step, 1.0).ok);
}

/// `l` saved in the mission record's version and loaded into a new one.
Localizer throughTheJournal(const Localizer& l, const world_model::LocalizationOptions& o) {
  ArchiveWriter w("mission", kMissionStateVersion);
  l.save(w);
  const std::string data = w.finish();
  ArchiveReader r(data, "test", "mission", kMissionStateVersion);
  Localizer back(o);
  back.load(r);
  r.end();
  return back;
}

// A re-alignment under way (after an odometry jump: the robot holds until
// a scan fixes the pose) is part of the journal: a mission killed during it
// goes on re-aligning when resumed, rather than driving on the prior alone.
TEST(Localizer, AReAlignmentUnderWayGoesOnAfterTheJournal) {
  Mapped m(twoRooms(12.0, 6.0, 1.0, Pose2{2.0, 2.0, 0.3}));
  const Pose2 truth = m.scan.sensor_pose;
  const Pose2 odom{5.0, -3.0, 1.0};  // where the jumped odometry has the sensor
  world_model::LocalizationOptions o;
  Localizer l(o);
  l.beginRealignment({truth.x + 0.6, truth.y - 0.4, truth.yaw + 0.08}, odom, /*keep_prior=*/true);
  Localizer back = throughTheJournal(l, o);
  ASSERT_TRUE(back.realigning());
  EXPECT_TRUE(back.realignKeepsPrior());
  Scan s = m.scan;
  s.sensor_pose = odom;
  EXPECT_TRUE(back.observe(&s, m.f.ctx.mapper.map())) << back.stats().last_rejection;
  EXPECT_EQ(back.stats().realign, "done");
  EXPECT_LT((back.correct(odom).position() - truth.position()).norm(), 0.06);
  // A record of version 8 holds none: read, it re-aligns no more.
  ArchiveWriter w("mission", 8);
  l.save(w);
  const std::string data = w.finish();
  ArchiveReader r(data, "test", "mission", 8);
  Localizer old(o);
  old.load(r);
  EXPECT_FALSE(old.realigning());
}

TEST(Localizer, TheDocksMarkerPullsThePoseToWhereItPutsTheRobotUnlessItIsFar) {
  world_model::LocalizationOptions o;
  o.enabled = true;
  const Pose2 dock{2.0, 1.0, M_PI / 2};
  const Pose2 truth{4.0, 3.0, 0.4};                  // where the robot stands
  const Pose2 seen = truth.inverse().compose(dock);  // the dock from it
  const Pose2 odom{4.6, 2.7, 0.45};                  // the odometry: 0.67 m and 3° off
  {
    Localizer l(o);
    EXPECT_TRUE(l.usesDockMarker());
    double last = (l.correct(odom).position() - truth.position()).norm();
    for (int i = 0; i < 60; ++i) {
      ASSERT_TRUE(l.sightDock(seen, dock, odom));
      const double err = (l.correct(odom).position() - truth.position()).norm();
      EXPECT_LT(err, last + 1e-12);
      last = err;
    }
    EXPECT_LT(last, 0.01);
    EXPECT_LT(std::abs(wrapAngle(l.correct(odom).yaw - truth.yaw)), 0.2 * M_PI / 180);
    EXPECT_EQ(l.stats().dock_sightings, 60);
    EXPECT_NEAR(l.stats().dock_largest_offset, (odom.position() - truth.position()).norm(), 1e-9);
    // Round trip through the journal: the count and the correction.
    Localizer back = throughTheJournal(l, o);
    EXPECT_EQ(back.stats().dock_sightings, 60);
    EXPECT_NEAR(back.correct(odom).x, l.correct(odom).x, 1e-12);
  }
  {
    // Seven metres off: another marker, or a wrong detection.
    Localizer l(o);
    const Pose2 far_odom{11.0, 3.0, 0.4};
    EXPECT_FALSE(l.sightDock(seen, dock, far_odom));
    EXPECT_EQ(l.stats().dock_refused, 1);
    EXPECT_NE(l.stats().last_rejection.find("the dock's marker puts the robot 7.00 m"), std::string::npos)
        << l.stats().last_rejection;
    EXPECT_NEAR(l.correct(far_odom).x, far_odom.x, 1e-12);
  }
  {
    // Nine metres and 4° off, sighting after sighting while the robot
    // drives on: the marker, and the pose held is lost (terminal seed 4,
    // stop 53). The terminal's dock, 15 m from the map's origin, with the
    // simulator's camera noise (0.03 m, 0.03 rad): each sighting's
    // correction swings 0.45 m about the origin, the dock where the
    // odometry has it 3 cm. A wrong detection in between restarts the count;
    // the dock_jump_after-th that agrees makes the pose jump, to within a
    // few centimetres of the truth.
    const Pose2 terminal_dock{2.0, 15.0, M_PI / 2};
    o.dock_jump_after = 20;
    Localizer l(o);
    const Pose2 drift{9.0, 0.5, 4.0 * M_PI / 180};  // the odometry's frame in the map's
    std::mt19937 gen(7);
    auto gaussian = [&]() {  // Box-Muller: the same draws on every platform
      const double u1 = (gen() + 1.0) / 4294967297.0, u2 = gen() / 4294967296.0;
      return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
    };
    auto at = [&](double along) { return Pose2{2.0 + along, 12.0, M_PI / 2}; };
    auto shownFrom = [&](const Pose2& robot, const Pose2& marker) {
      const Pose2 t = robot.inverse().compose(marker);
      return Pose2{t.x + 0.03 * gaussian(), t.y + 0.03 * gaussian(), t.yaw + 0.03 * gaussian()};
    };
    auto sight = [&](Localizer& loc, double along, const Pose2& marker) {
      const Pose2 robot = at(along);
      return loc.sightDock(shownFrom(robot, marker), terminal_dock, drift.inverse().compose(robot));
    };
    for (int i = 0; i < 19; ++i) EXPECT_FALSE(sight(l, 0.05 * i, terminal_dock)) << i;
    // One that disagrees by 1 m: the count starts again from it.
    EXPECT_FALSE(sight(l, 1.0, {terminal_dock.x + 1.0, terminal_dock.y, terminal_dock.yaw}));
    for (int i = 0; i < 19; ++i) EXPECT_FALSE(sight(l, 1.0 + 0.05 * i, terminal_dock)) << i;
    EXPECT_EQ(l.stats().dock_jumps, 0);
    EXPECT_EQ(l.stats().dock_refused, 39);
    // Through the journal, the run goes on: its 20th sighting jumps.
    Localizer back = throughTheJournal(l, o);
    const Pose2 robot = at(2.0), odom_at = drift.inverse().compose(robot);
    EXPECT_TRUE(back.sightDock(shownFrom(robot, terminal_dock), terminal_dock, odom_at));
    EXPECT_EQ(back.stats().dock_jumps, 1);
    EXPECT_EQ(back.stats().dock_refused, 39);
    EXPECT_LT((back.correct(odom_at).position() - robot.position()).norm(), 0.05);
    EXPECT_LT(std::abs(wrapAngle(back.correct(odom_at).yaw - robot.yaw)), 1.0 * M_PI / 180);
    // Off: refused however often.
    o.dock_jump_after = 0;
    Localizer never(o);
    for (int i = 0; i < 100; ++i) EXPECT_FALSE(sight(never, 0.01 * i, terminal_dock));
    EXPECT_EQ(never.stats().dock_jumps, 0);
    o.dock_jump_after = 20;
  }
  {
    // Off with matching (the simulator's perfect odometry), or by its own switch.
    world_model::LocalizationOptions off = o;
    off.enabled = false;
    Localizer a(off);
    EXPECT_FALSE(a.usesDockMarker());
    EXPECT_FALSE(a.sightDock(seen, dock, odom));
    off = o;
    off.dock_marker = false;
    Localizer b(off);
    EXPECT_FALSE(b.sightDock(seen, dock, odom));
    EXPECT_NEAR(b.correct(odom).x, odom.x, 1e-12);
  }
}

// A tracking lost (a run of scans with nothing to fit) while the robot goes
// on into a room its map never held: with track_new_ground, the first scan
// there is new ground, the tracking goes on from the pose held and maps it,
// and the next scans fit again; without it, it stays lost (before stop 48
// a loss in the terminal lasted to the end of the mission).
TEST(Localizer, ATrackingLostOnNewGroundGoesOnFromThePoseHeldAndMapsIt) {
  const hw::sim::World west = twoRooms(24.0, 6.0, 1.2, Pose2{2.0, 3.0, 0.0});
  const hw::sim::World east = twoRooms(24.0, 6.0, 1.2, Pose2{20.0, 3.0, 0.0});
  auto scans = [](MissionFixture& f, int n) {
    std::vector<Scan> out;
    f.sim.command({0.0, 0.0});
    while (static_cast<int>(out.size()) < n) {
      f.sim.step();
      if (std::optional<Scan> s = f.sim.pollScan()) out.push_back(*s);
    }
    return out;
  };
  MissionFixture in_west(west), in_east(east);
  const std::vector<Scan> west_scans = scans(in_west, 30), east_scans = scans(in_east, 20);
  auto run = [&](double new_ground) {
    world_model::LocalizationOptions o;
    o.enabled = true;
    o.track_new_ground = new_ground;
    Localizer l(o);
    MissionFixture f(west);
    f.look(2.0);
    for (Scan s : west_scans) {
      l.observe(&s, f.ctx.mapper.map());
      f.ctx.mapper.update(s, false);
    }
    EXPECT_GT(l.stats().track_applied, 20) << l.stats().last_rejection;
    // Lost: scans with no returns (a blinded sensor), more than lost_scans.
    Scan blind = west_scans.back();
    std::fill(blind.points.begin(), blind.points.end(), Eigen::Vector3f::Constant(NAN));
    std::fill(blind.range.begin(), blind.range.end(), 0.0f);
    for (int i = 0; i <= o.lost_scans + 1; ++i) {
      Scan s = blind;
      s.stamp += 0.1 * (i + 1);
      l.observe(&s, f.ctx.mapper.map());
    }
    EXPECT_EQ(l.stats().track_lost, 1) << l.stats().last_rejection;
    // In the east room (the odometry is perfect: the pose held is right).
    const int applied = l.stats().track_applied;
    for (Scan s : east_scans) {
      s.stamp += 10.0;
      l.observe(&s, f.ctx.mapper.map());
      f.ctx.mapper.update(s, false);
    }
    return l.stats().track_applied - applied;
  };
  const int with = run(world_model::LocalizationOptions{}.track_new_ground);
  const int without = run(0.0);
  EXPECT_GE(with, 15) << "the east room's scans fit once it is mapped";
  EXPECT_EQ(without, 0) << "lost, it never maps the east room";
}

}  // namespace
}  // namespace trolleybot::nodes
