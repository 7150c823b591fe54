#include "apps/trolley_fates.h"

#include <gtest/gtest.h>

namespace trolleybot::apps {
namespace {

using skills::KnownTrolley;

KnownTrolley known(int id, KnownTrolley::State state, Pose2 pose, std::string reason = "") {
  KnownTrolley k;
  k.id = id;
  k.state = state;
  k.pose = pose;
  k.first_seen = 10.0 * id;
  if (state == KnownTrolley::State::kCollected) k.collected_at = 10.0 * id + 5.0;
  k.reason = std::move(reason);
  return k;
}

WorldTrolley atStart(Pose2 start, bool collected) {
  WorldTrolley w;
  w.start = start;
  w.now = collected ? Pose2{2, 15, 0} : start;
  w.collected = collected;
  return w;
}

FateInputs base() {
  FateInputs in;
  in.dock = {2, 15, 0};
  in.dock_radius = 1.0;
  in.outcome = "complete";
  return in;
}

// Terminal seed 2 (stop 52): one trolley moved (its first track gone, it
// was delivered under a new id found where it was moved to) and one the
// robot gave up and put down (delivered under the id it was found again by,
// where the robot had put it). Both are at the dock; the report said the
// first was "gone".
TEST(TrolleyFates, ATrolleyDeliveredUnderAnotherIdIsCollectedAndNamesBoth) {
  FateInputs in = base();
  WorldTrolley moved = atStart({95, 32, 0}, true);
  moved.moves.push_back({633.0, {85.7, 36.6, 0}});
  in.world.push_back(moved);
  in.world.push_back(atStart({74, 28, 0}, true));
  in.world.push_back(atStart({60, 15, 0}, true));
  // Ids 4 and 6 were first seen where neither world trolley stood; 4 near the
  // moved one's new place (2.3 m off: too far for the move's own match), 6
  // where the robot put trolley 3 down.
  KnownTrolley gone = known(2, KnownTrolley::State::kGone, {95.4, 32.7, 0}, "not where it was seen");
  KnownTrolley failed = known(3, KnownTrolley::State::kFailed, {46.3, 32.5, 0}, "return failed");
  failed.found_at = Pose2{74.1, 28.1, 0};
  KnownTrolley late_a = known(4, KnownTrolley::State::kCollected, {2, 15, 0});
  late_a.found_at = Pose2{84.0, 38.0, 0};
  KnownTrolley late_b = known(6, KnownTrolley::State::kCollected, {2, 15, 0});
  late_b.found_at = Pose2{46.0, 33.0, 0};
  // Listed with 6 before 4: the pairing goes by place, not by order.
  in.mission = {known(1, KnownTrolley::State::kCollected, {2, 15, 0}), gone, failed, late_b, late_a};
  in.mission[0].found_at = Pose2{60.2, 15.1, 0};

  const std::vector<TrolleyFate> f = trolleyFates(in);
  ASSERT_EQ(f.size(), 3u);
  EXPECT_EQ(f[0].fate, "collected");
  EXPECT_EQ(f[0].mission_id, 4);
  EXPECT_NE(f[0].reason.find("delivered as the events' trolley 4"), std::string::npos) << f[0].reason;
  EXPECT_NE(f[0].reason.find("first seen as trolley 2 (gone"), std::string::npos) << f[0].reason;
  EXPECT_NE(f[0].reason.find("moved at 633 s"), std::string::npos) << f[0].reason;
  EXPECT_DOUBLE_EQ(f[0].first_seen, 20.0);    // trolley 2's
  EXPECT_DOUBLE_EQ(f[0].collected_at, 45.0);  // trolley 4's
  EXPECT_EQ(f[1].fate, "collected");
  EXPECT_EQ(f[1].mission_id, 6);
  EXPECT_NE(f[1].reason.find("first seen as trolley 3 (failed: return failed)"), std::string::npos) << f[1].reason;
  EXPECT_EQ(f[2].fate, "collected");
  EXPECT_EQ(f[2].mission_id, 1);
  EXPECT_EQ(f[2].reason, "");
  EXPECT_DOUBLE_EQ(f[2].collected_at, 15.0);
}

// The other fates as before: one the camera never confirmed, one given up,
// one still in the gripper, one released outside the dock, and a moved one
// whose only track went gone.
// Office seed 8 resumed (stop 54): a trolley moved to where the robot
// could not take it from was given up. One left where the base cannot
// fetch it is not counted reachable, and the reason says so; one moved to
// open floor still counts.
TEST(TrolleyFates, ATrolleyMovedOutOfTheBasesReachIsNotCountedReachable) {
  FateInputs in = base();
  WorldTrolley stuck = atStart({10, 14, 0}, false);
  stuck.moves.push_back({753.0, {9.8, 3.0, 0}});
  stuck.now = {9.8, 3.0, 0};
  stuck.fetchable_where_left = false;
  WorldTrolley open = stuck;
  open.start = {4, 4, 0};
  open.moves = {{300.0, {5, 8, 0}}};
  open.now = {5, 8, 0};
  open.fetchable_where_left = true;
  in.world = {stuck, open};
  in.mission = {known(3, KnownTrolley::State::kFailed, {9.8, 3.0, 0}, "approach failed")};
  in.mission[0].found_at = Pose2{9.8, 3.0, 0};
  const std::vector<TrolleyFate> f = trolleyFates(in);
  ASSERT_EQ(f.size(), 2u);
  EXPECT_FALSE(f[0].fetchable);
  EXPECT_NE(f[0].reason.find("moved to where the robot cannot fetch it"), std::string::npos) << f[0].reason;
  EXPECT_TRUE(f[1].fetchable) << f[1].reason;
}

TEST(TrolleyFates, TheOtherFatesSayWhatBecameOfEachTrolley) {
  FateInputs in = base();
  in.outcome = "timeout";
  in.world.push_back(atStart({10, 10, 0}, false));
  in.world.push_back(atStart({20, 10, 0}, false));
  in.world.push_back(atStart({30, 10, 0}, false));  // in the gripper
  WorldTrolley outside = atStart({40, 10, 0}, false);
  outside.now = {4.5, 15, 0};
  in.world.push_back(outside);
  WorldTrolley moved = atStart({50, 10, 0}, false);
  moved.moves.push_back({100.0, {55, 10, 0}});
  in.world.push_back(moved);
  in.world.push_back(atStart({60, 10, 0}, false));
  in.world.back().cut_off = true;
  in.door_closed_at = 120.0;
  in.mission = {known(1, KnownTrolley::State::kFailed, {20.1, 10, 0}, "grasp failed"),
                known(2, KnownTrolley::State::kHeld, {30, 10, 0}),
                known(3, KnownTrolley::State::kCollected, {40, 10, 0}),
                known(5, KnownTrolley::State::kGone, {50, 10, 0}, "not where it was seen")};

  const std::vector<TrolleyFate> f = trolleyFates(in);
  ASSERT_EQ(f.size(), 6u);
  EXPECT_EQ(f[0].fate, "never_seen");
  EXPECT_EQ(f[1].fate, "failed");
  EXPECT_EQ(f[1].reason, "grasp failed");
  EXPECT_EQ(f[2].fate, "held");
  EXPECT_EQ(f[2].reason, "in the gripper when the mission ended (timeout)");
  EXPECT_EQ(f[3].fate, "missed_dock");
  EXPECT_EQ(f[3].reason, "released 2.50 m from the dock's centre (its radius 1.00 m)");
  EXPECT_EQ(f[4].fate, "gone");
  EXPECT_EQ(f[4].reason, "not where it was seen; moved at 100 s to (55.0, 10.0)");
  EXPECT_EQ(f[5].fate, "never_seen");
  EXPECT_FALSE(f[5].fetchable);
  EXPECT_EQ(f[5].reason, "the camera never confirmed it; behind the door that closed at 120 s");
}

}  // namespace
}  // namespace trolleybot::apps
