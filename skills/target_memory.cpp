#include "skills/target_memory.h"

#include <algorithm>

#include "world_model/hybrid_mapper.h"

namespace trolleybot::skills {

namespace {

/// One more at `p` in `places` (places within `radius` are one); the count there.
int countAt(std::vector<std::pair<Vec2, int>>* places, const Vec2& p, double radius) {
  for (auto& [at, n] : *places)
    if ((at - p).norm() < radius) return ++n;
  places->push_back({p, 1});
  return 1;
}

int countNear(const std::vector<std::pair<Vec2, int>>& places, const Vec2& p, double radius) {
  for (const auto& [at, n] : places)
    if ((at - p).norm() < radius) return n;
  return 0;
}

}  // namespace

bool TargetMemory::near(const std::vector<Vec2>& places, const Vec2& p) const {
  for (const Vec2& b : places)
    if ((b - p).norm() < radius_) return true;
  return false;
}

bool TargetMemory::frontierGivenUp(const Vec2& p) const { return near(given_up_, p); }

bool TargetMemory::frontierOpen(const Vec2& p, const Polygon2* area) const {
  if (area && !area->empty() && !pointInPolygon(*area, p)) return false;
  return !frontierGivenUp(p);
}

int TargetMemory::openFrontiers(const std::vector<world_model::Frontier>& frontiers, const Polygon2* area) const {
  int n = 0;
  for (const world_model::Frontier& f : frontiers) n += frontierOpen(f.target, area);
  return n;
}

void TargetMemory::giveUpFrontier(const Vec2& p, bool retry_later) {
  given_up_.push_back(p);
  if (retry_later) failed_.push_back(p);
}

std::vector<Vec2> TargetMemory::retryFailedFrontiers(const std::function<bool(const Vec2&)>& still_open,
                                                     int max_retries) {
  std::vector<Vec2> back, still_failed;
  for (const Vec2& p : failed_) {
    if (countNear(retries_, p, radius_) >= max_retries || !still_open(p)) {
      still_failed.push_back(p);
      continue;
    }
    countAt(&retries_, p, radius_);
    given_up_.erase(
        std::remove_if(given_up_.begin(), given_up_.end(), [&](const Vec2& b) { return (b - p).norm() < 1e-9; }),
        given_up_.end());
    for (auto& [at, n] : failures_)
      if ((at - p).norm() < radius_) n = 0;
    back.push_back(p);
  }
  failed_ = std::move(still_failed);
  return back;
}

int TargetMemory::recordFailure(const Vec2& p) { return countAt(&failures_, p, radius_); }

int TargetMemory::recordFrontierVisit(const Vec2& p) { return countAt(&visits_, p, radius_); }

bool TargetMemory::proposalPending(const world_model::TrackedProposal& p) const {
  return (p.state == world_model::ProposalState::kNew || p.state == world_model::ProposalState::kInspected) &&
         !proposalGivenUp(p.centroid);
}

int TargetMemory::pendingProposals(const std::vector<world_model::TrackedProposal>& proposals) const {
  int n = 0;
  for (const world_model::TrackedProposal& p : proposals) n += proposalPending(p);
  return n;
}

bool TargetMemory::proposalGivenUp(const Vec2& centroid) const { return near(proposals_given_up_, centroid); }

void TargetMemory::giveUpProposal(const Vec2& centroid) { proposals_given_up_.push_back(centroid); }

int TargetMemory::recordProposalFailure(int id) { return ++proposal_failures_[id]; }

void TargetMemory::clearProposalFailures(int id) { proposal_failures_[id] = 0; }

bool TargetMemory::putOff(std::map<int, PutOff>* table, int id, double now, int max_deferrals, double defer_time) {
  PutOff& off = (*table)[id];
  if (off.deferrals >= max_deferrals) return false;
  ++off.deferrals;
  off.retry_after = now + defer_time;
  return true;
}

bool TargetMemory::isPutOff(const std::map<int, PutOff>& table, int id, double now) {
  const auto it = table.find(id);
  return it != table.end() && it->second.retry_after > now;
}

int TargetMemory::deferralsOf(const std::map<int, PutOff>& table, int id) {
  const auto it = table.find(id);
  return it == table.end() ? 0 : it->second.deferrals;
}

bool TargetMemory::endPutOffs(std::map<int, PutOff>* table, double now) {
  bool any = false;
  for (auto& [id, off] : *table)
    if (off.retry_after > now) {
      off.retry_after = now;
      any = true;
    }
  return any;
}

bool TargetMemory::putOffProposal(int id, double now, int max_deferrals, double defer_time) {
  return putOff(&put_off_, id, now, max_deferrals, defer_time);
}
bool TargetMemory::proposalPutOff(int id, double now) const { return isPutOff(put_off_, id, now); }
int TargetMemory::proposalDeferrals(int id) const { return deferralsOf(put_off_, id); }
bool TargetMemory::endProposalPutOffs(double now) { return endPutOffs(&put_off_, now); }

bool TargetMemory::putOffTrolley(int id, double now, int max_deferrals, double defer_time) {
  return putOff(&trolleys_put_off_, id, now, max_deferrals, defer_time);
}
bool TargetMemory::trolleyPutOff(int id, double now) const { return isPutOff(trolleys_put_off_, id, now); }
int TargetMemory::trolleyDeferrals(int id) const { return deferralsOf(trolleys_put_off_, id); }
bool TargetMemory::endTrolleyPutOffs(double now) { return endPutOffs(&trolleys_put_off_, now); }

}  // namespace trolleybot::skills
