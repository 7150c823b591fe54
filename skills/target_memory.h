#pragma once
/// What the mission remembers of its targets between selections: the
/// frontiers and proposals it gave up, the places where navigation failed
/// or a frontier target was done, the proposals put off for a while, the
/// selections that found no way to a target. One definition of an *open*
/// target — a frontier inside the exploration area that was not given up, a
/// proposal not yet judged and not given up — read by the target selector
/// (SelectionInput::memory), by ExplorationComplete and by the report.
///
/// Places are compared within `radius` (selection.blacklist_radius): targets
/// that near one another are one place. Pure bookkeeping: no map, no clock
/// of its own (the caller passes `now`), so it is unit-tested alone.

#include <functional>
#include <map>
#include <utility>
#include <vector>

#include "common/archive.h"
#include "common/geometry.h"

namespace trolleybot::world_model {
struct Frontier;
struct TrackedProposal;
}  // namespace trolleybot::world_model

namespace trolleybot::skills {

class TargetMemory {
 public:
  explicit TargetMemory(double radius = 1.0) : radius_(radius) {}
  double radius() const { return radius_; }

  // ---------------------------------------------------------------- frontiers

  /// A frontier target at `p` was given up (within radius of a place given up).
  bool frontierGivenUp(const Vec2& p) const;
  /// Inside `area` (null or empty: everywhere) and not given up.
  bool frontierOpen(const Vec2& p, const Polygon2* area) const;
  /// The frontier pieces that are still exploration targets.
  int openFrontiers(const std::vector<world_model::Frontier>& frontiers, const Polygon2* area) const;
  /// Gives up the frontier target at `p`. `retry_later`: it was not reached
  /// (navigation failed, or it was only looked at from a viewpoint), so
  /// retryFailedFrontiers() may bring it back once nothing else is left.
  void giveUpFrontier(const Vec2& p, bool retry_later);
  /// Frontiers given up with retry_later that `still_open` says are still
  /// frontiers and came back fewer than `max_retries` times come off the
  /// given-up list, their failure counts reset; returns them.
  std::vector<Vec2> retryFailedFrontiers(const std::function<bool(const Vec2&)>& still_open, int max_retries);
  const std::vector<Vec2>& givenUpFrontiers() const { return given_up_; }
  /// Frontiers given up after failed navigations, still waiting for a retry.
  const std::vector<Vec2>& failedFrontiers() const { return failed_; }

  /// Counts a navigation failure at `p`; returns the count at that place.
  int recordFailure(const Vec2& p);
  /// Counts a frontier target done at `p`; returns the count at that place.
  int recordFrontierVisit(const Vec2& p);

  // ---------------------------------------------------------------- proposals

  /// Not yet judged (new or inspected) and not given up.
  bool proposalPending(const world_model::TrackedProposal& p) const;
  int pendingProposals(const std::vector<world_model::TrackedProposal>& proposals) const;
  bool proposalGivenUp(const Vec2& centroid) const;
  /// Proposals near `centroid` are not selected again.
  void giveUpProposal(const Vec2& centroid);
  /// Counts a failure with proposal `id` (a navigation to its viewpoint that
  /// failed, a selection that found none reachable); returns the count.
  int recordProposalFailure(int id);
  void clearProposalFailures(int id);
  /// Puts proposal `id` off until now + `defer_time` while it has deferrals
  /// left (`max_deferrals`); false when none is left.
  bool putOffProposal(int id, double now, int max_deferrals, double defer_time);
  /// Put off and not yet due at `now`.
  bool proposalPutOff(int id, double now) const;
  int proposalDeferrals(int id) const;
  /// Every proposal put off is due now; true when any was waiting.
  bool endProposalPutOffs(double now);

  // ---------------------------------------------------------------- trolleys

  /// As for proposals: trolley `id` put off until now + `defer_time` while it
  /// has deferrals left; false when none is left.
  bool putOffTrolley(int id, double now, int max_deferrals, double defer_time);
  bool trolleyPutOff(int id, double now) const;
  int trolleyDeferrals(int id) const;
  /// Every trolley put off is due now; true when any was waiting.
  bool endTrolleyPutOffs(double now);
  /// Counts a selection that found no path to trolley `id`; returns the count.
  int recordTrolleyDrop(int id) { return ++trolley_drops_[id]; }
  void clearTrolleyDrops(int id) { trolley_drops_[id] = 0; }

  /// All of it (the journal); load() keeps this memory's radius.
  void save(ArchiveWriter& w) const;
  void load(ArchiveReader& r);

 private:
  struct PutOff {
    int deferrals = 0;
    double retry_after = -1.0;
  };
  bool near(const std::vector<Vec2>& places, const Vec2& p) const;

  double radius_;
  std::vector<Vec2> given_up_;  ///< frontier targets given up
  std::vector<Vec2> failed_;    ///< of those, the ones not reached (retried when nothing else is left)
  std::vector<std::pair<Vec2, int>> retries_, failures_, visits_;
  std::vector<Vec2> proposals_given_up_;
  std::map<int, int> proposal_failures_, trolley_drops_;
  std::map<int, PutOff> put_off_, trolleys_put_off_;
  static bool putOff(std::map<int, PutOff>* table, int id, double now, int max_deferrals, double defer_time);
  static bool isPutOff(const std::map<int, PutOff>& table, int id, double now);
  static int deferralsOf(const std::map<int, PutOff>& table, int id);
  static bool endPutOffs(std::map<int, PutOff>* table, double now);
};

}  // namespace trolleybot::skills
