#include "skills/trolley_registry.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace trolleybot::skills {

const char* toString(TargetKind k) {
  switch (k) {
    case TargetKind::kNone: return "none";
    case TargetKind::kFrontier: return "frontier";
    case TargetKind::kProposal: return "proposal";
    case TargetKind::kTrolley: return "trolley";
  }
  return "?";
}

bool parseTargetKind(const std::string& s, TargetKind* out) {
  for (TargetKind k : {TargetKind::kNone, TargetKind::kFrontier, TargetKind::kProposal, TargetKind::kTrolley})
    if (s == toString(k)) {
      *out = k;
      return true;
    }
  return false;
}

const char* toString(KnownTrolley::State s) {
  switch (s) {
    case KnownTrolley::State::kSeen: return "seen";
    case KnownTrolley::State::kHeld: return "held";
    case KnownTrolley::State::kCollected: return "collected";
    case KnownTrolley::State::kFailed: return "failed";
    case KnownTrolley::State::kGone: return "gone";
  }
  return "?";
}

TrolleyRegistry::TrolleyRegistry(const ManipulationOptions& options) : options_(options) {}

TrolleyRegistry::Observation TrolleyRegistry::observe(const std::vector<Pose2>& detections, double t,
                                                      const std::vector<world_model::TrackedProposal>& proposals) {
  Observation out;
  // Tentative trolleys not seen again in time are dropped.
  tentative_.erase(std::remove_if(tentative_.begin(), tentative_.end(),
                                  [&](const Tentative& c) { return t - c.last_seen > options_.confirm_window; }),
                   tentative_.end());
  for (const Pose2& d : detections) {
    if (!d.isFinite()) continue;
    KnownTrolley* best = nullptr;
    double best_d = options_.trolley_match_distance;
    for (KnownTrolley& k : trolleys_) {
      // Not the held one (it is in the gripper), not one gone (it is not there).
      if (k.state == KnownTrolley::State::kHeld || k.state == KnownTrolley::State::kGone) continue;
      const double dist = (k.pose.position() - d.position()).norm();
      if (dist < best_d) {
        best_d = dist;
        best = &k;
      }
    }
    std::vector<Pose2> earlier;  // a tentative trolley's sightings before this one
    if (!best) {
      // Tentative until seen often enough.
      Tentative* cand = nullptr;
      double cd = options_.trolley_match_distance;
      for (Tentative& c : tentative_) {
        const double dist = (c.sightings.back().position() - d.position()).norm();
        if (dist < cd && c.last_seen < t) {  // one sighting per frame
          cd = dist;
          cand = &c;
        }
      }
      if (!cand && options_.min_sightings > 1) {
        tentative_.push_back({d, {d}, t, t});
        continue;
      }
      double first_seen = t;
      if (cand) {
        cand->sightings.push_back(d);
        cand->last_seen = t;
        if (static_cast<int>(cand->sightings.size()) < options_.min_sightings) continue;
        earlier.assign(cand->sightings.begin(), cand->sightings.end() - 1);
        first_seen = cand->first_seen;
        tentative_.erase(tentative_.begin() + (cand - tentative_.data()));
      }
      KnownTrolley k;
      k.id = next_id_++;
      k.pose = earlier.empty() ? d : earlier.front();
      k.first_seen = first_seen;
      trolleys_.push_back(k);
      best = &trolleys_.back();
      // The proposal it stands on, if any.
      double pd = options_.proposal_match_distance;
      for (const world_model::TrackedProposal& p : proposals) {
        if (p.state == world_model::ProposalState::kRejected || p.state == world_model::ProposalState::kTrolley)
          continue;
        const double dist = (p.centroid - d.position()).norm();
        if (dist < pd) {
          pd = dist;
          best->proposal = p.id;
        }
      }
      if (best->proposal >= 0) out.confirmed.push_back({best->id, best->proposal});
      out.created.push_back(best->id);
    }
    if (best->state != KnownTrolley::State::kSeen) continue;
    // Running mean of the sightings (positions; headings on the circle),
    // exponential past sighting_memory of them.
    earlier.push_back(d);
    for (const Pose2& e : earlier) {
      const int memory = options_.sighting_memory;
      const double n = memory > 0 ? std::min(best->sightings, memory) : best->sightings;
      const Vec2 p = (best->pose.position() * n + e.position()) / (n + 1.0);
      const double c = std::cos(best->pose.yaw) * n + std::cos(e.yaw),
                   s = std::sin(best->pose.yaw) * n + std::sin(e.yaw);
      best->pose = {p.x(), p.y(), std::atan2(s, c)};
      ++best->sightings;
    }
    best->last_seen = t;
    best->missed = 0;
    bool listed = false;
    for (int id : out.in_view) listed = listed || id == best->id;
    if (!listed) out.in_view.push_back(best->id);
  }
  return out;
}

KnownTrolley* TrolleyRegistry::find(int id) {
  for (KnownTrolley& k : trolleys_)
    if (k.id == id) return &k;
  return nullptr;
}

const KnownTrolley* TrolleyRegistry::find(int id) const {
  for (const KnownTrolley& k : trolleys_)
    if (k.id == id) return &k;
  return nullptr;
}

bool TrolleyRegistry::setState(int id, KnownTrolley::State state, double t, const std::string& reason) {
  KnownTrolley* k = find(id);
  if (!k) return false;
  k->state = state;
  if (state == KnownTrolley::State::kCollected) k->collected_at = t;
  k->gone_at = state == KnownTrolley::State::kGone ? t : -1.0;
  if (!reason.empty()) k->reason = reason;
  return true;
}

void TrolleyRegistry::restore(std::vector<KnownTrolley> trolleys) {
  trolleys_ = std::move(trolleys);
  next_id_ = 0;
  for (const KnownTrolley& k : trolleys_) next_id_ = std::max(next_id_, k.id + 1);
}

void TrolleyRegistry::save(ArchiveWriter& w) const {
  w.section("trolleys");
  w.i64(next_id_);
  w.u64(trolleys_.size());
  for (const KnownTrolley& k : trolleys_) {
    w.i32(k.id);
    w.pose(k.pose);
    w.boolean(k.found_at.has_value());
    if (k.found_at) w.pose(*k.found_at);
    w.u8(static_cast<uint8_t>(k.state));
    w.i32(k.sightings);
    w.f64(k.first_seen);
    w.f64(k.last_seen);
    w.f64(k.collected_at);
    w.i32(k.grasp_attempts);
    w.i32(k.slips);
    w.boolean(k.slipped);
    w.i32(k.missed);
    w.i32(k.proposal);
    w.boolean(k.lidar_seen);
    w.boolean(k.lidar_looked);
    w.u8(static_cast<uint8_t>(k.arrival));
    w.f64(k.gone_at);
    w.str(k.reason);
  }
  w.u64(tentative_.size());
  for (const Tentative& t : tentative_) {
    w.pose(t.pose);
    w.u64(t.sightings.size());
    for (const Pose2& p : t.sightings) w.pose(p);
    w.f64(t.first_seen);
    w.f64(t.last_seen);
  }
}

void TrolleyRegistry::load(ArchiveReader& r) {
  r.section("trolleys");
  next_id_ = static_cast<int>(r.range("next trolley id", 0, 1 << 30));
  const uint64_t n = r.count("trolleys", 60);
  trolleys_.clear();
  for (uint64_t i = 0; i < n; ++i) {
    KnownTrolley k;
    k.id = r.i32("trolley id");
    if (k.id < 0 || k.id >= next_id_) r.fail("trolley id " + std::to_string(k.id) + " is not below the next id");
    k.pose = r.pose("trolley pose");
    if (r.boolean("trolley moved flag")) k.found_at = r.pose("trolley found at");
    const uint8_t st = r.u8("trolley state");
    if (st > static_cast<uint8_t>(KnownTrolley::State::kGone)) r.fail("an unknown trolley state");
    k.state = static_cast<KnownTrolley::State>(st);
    k.sightings = r.i32("trolley sightings");
    k.first_seen = r.finite("trolley first seen");
    k.last_seen = r.finite("trolley last seen");
    k.collected_at = r.finite("trolley collected at");
    k.grasp_attempts = r.i32("grasp attempts");
    k.slips = r.i32("slips");
    k.slipped = r.boolean("slipped");
    k.missed = r.i32("missed");
    k.proposal = r.i32("trolley proposal");
    k.lidar_seen = r.version() >= 3 ? r.boolean("trolley seen by the LiDAR") : true;  // before: as it was
    // Before version 5 the LiDAR's silence counted however far the camera saw it from.
    k.lidar_looked = r.version() >= 5 ? r.boolean("trolley seen near") : true;
    if (r.version() >= 6) {  // before: not judged
      const uint8_t a = r.u8("trolley arrival");
      if (a > static_cast<uint8_t>(KnownTrolley::Arrival::kPut)) r.fail("an unknown trolley arrival");
      k.arrival = static_cast<KnownTrolley::Arrival>(a);
    }
    if (r.version() >= 8)
      k.gone_at = r.finite("trolley gone at");
    else if (k.state == KnownTrolley::State::kGone)
      k.gone_at = k.last_seen;  // before: not kept (moved after its last sighting)
    k.reason = r.str("trolley reason");
    trolleys_.push_back(std::move(k));
  }
  const uint64_t m = r.count("tentative trolleys", 48);
  tentative_.clear();
  for (uint64_t i = 0; i < m; ++i) {
    Tentative t;
    t.pose = r.pose("tentative pose");
    const uint64_t k = r.count("tentative sightings", 24);
    for (uint64_t j = 0; j < k; ++j) t.sightings.push_back(r.pose("tentative sighting"));
    t.first_seen = r.finite("tentative first seen");
    t.last_seen = r.finite("tentative last seen");
    tentative_.push_back(std::move(t));
  }
}

}  // namespace trolleybot::skills
