// TargetMemory alone: what the mission remembers of its targets, without a
// simulator or a map beyond hand-made frontiers and proposals.

#include "skills/target_memory.h"

#include <gtest/gtest.h>

#include "world_model/hybrid_mapper.h"

namespace trolleybot::skills {
namespace {

world_model::Frontier frontierAt(double x, double y) {
  world_model::Frontier f;
  f.target = {x, y};
  f.cells = {{x, y}};
  return f;
}

world_model::TrackedProposal proposal(int id, double x, double y, world_model::ProposalState s) {
  world_model::TrackedProposal p;
  p.id = id;
  p.centroid = {x, y};
  p.state = s;
  return p;
}

TEST(TargetMemory, AFrontierGivenUpClosesItsPlaceOnly) {
  TargetMemory m(1.0);
  const std::vector<world_model::Frontier> fs = {frontierAt(0, 0), frontierAt(0.5, 0), frontierAt(5, 0)};
  EXPECT_EQ(m.openFrontiers(fs, nullptr), 3);
  m.giveUpFrontier({0.2, 0.0}, false);
  EXPECT_TRUE(m.frontierGivenUp({0.0, 0.0}));
  EXPECT_TRUE(m.frontierGivenUp({0.5, 0.0})) << "within the radius: the same place";
  EXPECT_FALSE(m.frontierGivenUp({5.0, 0.0}));
  EXPECT_EQ(m.openFrontiers(fs, nullptr), 1);
}

TEST(TargetMemory, AFrontierOutsideTheAreaIsNotOpen) {
  TargetMemory m(1.0);
  const Polygon2 area = rectanglePolygon({0, 0}, {10, 10});
  EXPECT_TRUE(m.frontierOpen({5, 5}, &area));
  EXPECT_FALSE(m.frontierOpen({12, 5}, &area));
  EXPECT_TRUE(m.frontierOpen({12, 5}, nullptr)) << "no area: everywhere";
  const Polygon2 none;
  EXPECT_TRUE(m.frontierOpen({12, 5}, &none)) << "an empty area: everywhere";
}

TEST(TargetMemory, FailuresAndVisitsCountPerPlace) {
  TargetMemory m(1.0);
  EXPECT_EQ(m.recordFailure({0, 0}), 1);
  EXPECT_EQ(m.recordFailure({0.4, 0.3}), 2);
  EXPECT_EQ(m.recordFailure({3, 0}), 1);
  EXPECT_EQ(m.recordFrontierVisit({0, 0}), 1) << "visits count apart from failures";
  EXPECT_EQ(m.recordFrontierVisit({0.1, 0}), 2);
}

TEST(TargetMemory, OnlyFrontiersNotReachedComeBackAndOnlyAsOftenAsAllowed) {
  TargetMemory m(1.0);
  m.giveUpFrontier({0, 0}, false);  // reached and still open: final
  m.giveUpFrontier({5, 0}, true);   // navigation failed: may come back
  m.giveUpFrontier({9, 0}, true);   // navigation failed, but explored since
  m.recordFailure({5, 0});
  m.recordFailure({5, 0});
  auto open = [](const Vec2& p) { return p.x() < 8.0; };
  std::vector<Vec2> back = m.retryFailedFrontiers(open, 1);
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0], Vec2(5, 0));
  EXPECT_FALSE(m.frontierGivenUp({5, 0}));
  EXPECT_TRUE(m.frontierGivenUp({0, 0}));
  EXPECT_TRUE(m.frontierGivenUp({9, 0}));
  EXPECT_EQ(m.recordFailure({5, 0}), 1) << "its failures start afresh";
  // Given up again: the one retry is used.
  m.giveUpFrontier({5, 0}, true);
  EXPECT_TRUE(m.retryFailedFrontiers(open, 1).empty());
  EXPECT_TRUE(m.frontierGivenUp({5, 0}));
  EXPECT_EQ(m.failedFrontiers().size(), 2u) << "still waiting: (9, 0) and (5, 0)";
  // No retries at all.
  TargetMemory none(1.0);
  none.giveUpFrontier({5, 0}, true);
  EXPECT_TRUE(none.retryFailedFrontiers(open, 0).empty());
}

TEST(TargetMemory, APendingProposalIsNeitherJudgedNorGivenUp) {
  TargetMemory m(1.0);
  using S = world_model::ProposalState;
  const std::vector<world_model::TrackedProposal> ps = {proposal(1, 0, 0, S::kNew), proposal(2, 4, 0, S::kInspected),
                                                        proposal(3, 8, 0, S::kRejected),
                                                        proposal(4, 12, 0, S::kTrolley)};
  EXPECT_EQ(m.pendingProposals(ps), 2);
  m.giveUpProposal({0.3, 0.0});
  EXPECT_FALSE(m.proposalPending(ps[0]));
  EXPECT_TRUE(m.proposalPending(ps[1]));
  EXPECT_EQ(m.pendingProposals(ps), 1);
  EXPECT_FALSE(m.frontierGivenUp({0.3, 0.0})) << "proposals and frontiers are given up apart";
}

TEST(TargetMemory, AProposalIsPutOffUntilItsTimeAsOftenAsAllowed) {
  TargetMemory m(1.0);
  EXPECT_FALSE(m.proposalPutOff(7, 0.0));
  EXPECT_TRUE(m.putOffProposal(7, 10.0, 2, 60.0));
  EXPECT_TRUE(m.proposalPutOff(7, 69.0));
  EXPECT_FALSE(m.proposalPutOff(7, 70.0));
  EXPECT_TRUE(m.putOffProposal(7, 80.0, 2, 60.0));
  EXPECT_EQ(m.proposalDeferrals(7), 2);
  EXPECT_FALSE(m.putOffProposal(7, 150.0, 2, 60.0)) << "deferrals used up";
  // Nothing else left: every put-off proposal is due now.
  EXPECT_TRUE(m.proposalPutOff(7, 100.0));
  EXPECT_TRUE(m.endProposalPutOffs(100.0));
  EXPECT_FALSE(m.proposalPutOff(7, 100.0));
  EXPECT_FALSE(m.endProposalPutOffs(100.0)) << "none was waiting any more";
}

TEST(TargetMemory, TrolleysArePutOffApartFromProposals) {
  TargetMemory m(1.0);
  EXPECT_TRUE(m.putOffTrolley(3, 0.0, 1, 60.0));
  EXPECT_TRUE(m.trolleyPutOff(3, 30.0));
  EXPECT_FALSE(m.proposalPutOff(3, 30.0)) << "proposal 3 is another target";
  EXPECT_FALSE(m.putOffTrolley(3, 100.0, 1, 60.0));
  EXPECT_EQ(m.trolleyDeferrals(3), 1);
  EXPECT_TRUE(m.endTrolleyPutOffs(30.0));
  EXPECT_FALSE(m.trolleyPutOff(3, 30.0));
}

TEST(TargetMemory, FailuresOfProposalsAndDropsOfTrolleysCountPerId) {
  TargetMemory m(1.0);
  EXPECT_EQ(m.recordProposalFailure(1), 1);
  EXPECT_EQ(m.recordProposalFailure(1), 2);
  EXPECT_EQ(m.recordProposalFailure(2), 1);
  m.clearProposalFailures(1);
  EXPECT_EQ(m.recordProposalFailure(1), 1);
  EXPECT_EQ(m.recordTrolleyDrop(1), 1) << "trolley ids count apart from proposal ids";
  EXPECT_EQ(m.recordTrolleyDrop(1), 2);
  m.clearTrolleyDrops(1);
  EXPECT_EQ(m.recordTrolleyDrop(1), 1);
}

}  // namespace
}  // namespace trolleybot::skills
