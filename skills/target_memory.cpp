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

namespace {
void savePlaces(ArchiveWriter& w, const std::vector<Vec2>& v) {
  w.u64(v.size());
  for (const Vec2& p : v) w.vec2(p);
}
std::vector<Vec2> loadPlaces(ArchiveReader& r, const char* what) {
  const uint64_t n = r.count(what, 16);
  std::vector<Vec2> v;
  for (uint64_t i = 0; i < n; ++i) v.push_back(r.vec2(what));
  return v;
}
void saveCounted(ArchiveWriter& w, const std::vector<std::pair<Vec2, int>>& v) {
  w.u64(v.size());
  for (const auto& [p, k] : v) {
    w.vec2(p);
    w.i32(k);
  }
}
std::vector<std::pair<Vec2, int>> loadCounted(ArchiveReader& r, const char* what) {
  const uint64_t n = r.count(what, 20);
  std::vector<std::pair<Vec2, int>> v;
  for (uint64_t i = 0; i < n; ++i) {
    const Vec2 p = r.vec2(what);
    v.push_back({p, r.i32(what)});
  }
  return v;
}
void saveCounts(ArchiveWriter& w, const std::map<int, int>& m) {
  w.u64(m.size());
  for (const auto& [id, k] : m) {
    w.i32(id);
    w.i32(k);
  }
}
std::map<int, int> loadCounts(ArchiveReader& r, const char* what) {
  const uint64_t n = r.count(what, 8);
  std::map<int, int> m;
  for (uint64_t i = 0; i < n; ++i) {
    const int id = r.i32(what);
    m[id] = r.i32(what);
  }
  return m;
}
}  // namespace

void TargetMemory::save(ArchiveWriter& w) const {
  w.section("target memory");
  savePlaces(w, given_up_);
  savePlaces(w, failed_);
  saveCounted(w, retries_);
  saveCounted(w, failures_);
  saveCounted(w, visits_);
  savePlaces(w, proposals_given_up_);
  saveCounts(w, proposal_failures_);
  saveCounts(w, trolley_drops_);
  for (const std::map<int, PutOff>* table : {&put_off_, &trolleys_put_off_}) {
    w.u64(table->size());
    for (const auto& [id, p] : *table) {
      w.i32(id);
      w.i32(p.deferrals);
      w.f64(p.retry_after);
    }
  }
}

void TargetMemory::load(ArchiveReader& r) {
  r.section("target memory");
  given_up_ = loadPlaces(r, "frontiers given up");
  failed_ = loadPlaces(r, "frontiers failed");
  retries_ = loadCounted(r, "frontier retries");
  failures_ = loadCounted(r, "navigation failures");
  visits_ = loadCounted(r, "frontier visits");
  proposals_given_up_ = loadPlaces(r, "proposals given up");
  proposal_failures_ = loadCounts(r, "proposal failures");
  trolley_drops_ = loadCounts(r, "trolley drops");
  for (std::map<int, PutOff>* table : {&put_off_, &trolleys_put_off_}) {
    const uint64_t n = r.count("put-offs", 16);
    table->clear();
    for (uint64_t i = 0; i < n; ++i) {
      const int id = r.i32("put-off id");
      PutOff p;
      p.deferrals = r.i32("put-off deferrals");
      p.retry_after = r.finite("put-off until");
      (*table)[id] = p;
    }
  }
}

}  // namespace trolleybot::skills
