#include "apps/trolley_fates.h"

#include <algorithm>
#include <cstdio>
#include <limits>

namespace trolleybot::apps {
namespace {

using skills::KnownTrolley;

constexpr double kMatchRadius = 1.5;  // [m]

Vec2 firstPlace(const KnownTrolley& kt) { return kt.found_at.value_or(kt.pose).position(); }

void append(std::string& reason, const std::string& what) {
  if (what.empty()) return;
  reason += (reason.empty() ? "" : "; ") + what;
}

}  // namespace

std::vector<TrolleyFate> trolleyFates(const FateInputs& in) {
  const std::vector<KnownTrolley>& mission = in.mission;
  std::vector<TrolleyFate> fates;
  std::vector<bool> used(mission.size(), false);
  std::vector<int> matched(in.world.size(), -1);  // index into mission
  std::vector<std::string> moved(in.world.size());
  for (size_t i = 0; i < in.world.size(); ++i) {
    const WorldTrolley& w = in.world[i];
    // The mission's trolley first seen nearest to where this one stood
    // (found_at: where it stood before the robot first put it down elsewhere).
    double best = kMatchRadius;
    for (size_t k = 0; k < mission.size(); ++k) {
      const double d = (firstPlace(mission[k]) - w.start.position()).norm();
      if (!used[k] && d < best) {
        best = d;
        matched[i] = static_cast<int>(k);
      }
    }
    if (matched[i] >= 0) used[matched[i]] = true;
    // Moved by someone (sim.faults.trolleys_moved): the mission's trolley seen at its new place, if any.
    for (const WorldTrolley::Move& m : w.moves) {
      char buf[120];
      std::snprintf(buf, sizeof buf, "moved at %.0f s to (%.1f, %.1f)", m.t, m.to.x, m.to.y);
      moved[i] = buf;
      for (size_t k = 0; k < mission.size(); ++k)
        if (!used[k] && (firstPlace(mission[k]) - m.to.position()).norm() < kMatchRadius) {
          matched[i] = static_cast<int>(k);
          used[k] = true;
        }
    }
  }
  // Delivered under another id: a trolley at the dock whose match was not
  // delivered (or that matched none), and a delivered mission trolley that
  // matched no world trolley. Paired nearest first, from where the world's
  // trolley was last known: where it was moved to if the mission lost it,
  // else where the mission last had it (put down there), else where it stood.
  std::vector<int> delivered_as(in.world.size(), -1);
  {
    std::vector<size_t> want, spare;
    for (size_t i = 0; i < in.world.size(); ++i)
      if (in.world[i].collected && (matched[i] < 0 || mission[matched[i]].state != KnownTrolley::State::kCollected))
        want.push_back(i);
    for (size_t k = 0; k < mission.size(); ++k)
      if (!used[k] && mission[k].state == KnownTrolley::State::kCollected) spare.push_back(k);
    auto lastKnown = [&](size_t i) {
      const bool gone = matched[i] < 0 || mission[matched[i]].state == KnownTrolley::State::kGone;
      if (gone && !in.world[i].moves.empty()) return in.world[i].moves.back().to.position();
      if (matched[i] >= 0) return mission[matched[i]].pose.position();
      return in.world[i].start.position();
    };
    while (!want.empty() && !spare.empty()) {
      double best = std::numeric_limits<double>::infinity();
      size_t bw = 0, bs = 0;
      for (size_t a = 0; a < want.size(); ++a)
        for (size_t b = 0; b < spare.size(); ++b) {
          const double d = (firstPlace(mission[spare[b]]) - lastKnown(want[a])).norm();
          if (d < best) {
            best = d;
            bw = a;
            bs = b;
          }
        }
      delivered_as[want[bw]] = static_cast<int>(spare[bs]);
      want.erase(want.begin() + static_cast<long>(bw));
      spare.erase(spare.begin() + static_cast<long>(bs));
    }
  }

  for (size_t i = 0; i < in.world.size(); ++i) {
    const WorldTrolley& w = in.world[i];
    TrolleyFate f;
    f.world_index = static_cast<int>(i);
    f.pose = w.start;
    f.fetchable = in.dock_reachable && w.fetchable;
    const KnownTrolley* kt = matched[i] >= 0 ? &mission[matched[i]] : nullptr;
    if (kt) f.mission_id = kt->id;
    if (w.collected) {
      f.fate = "collected";
      if (delivered_as[i] >= 0) {
        const KnownTrolley& d = mission[delivered_as[i]];
        char buf[200];
        if (kt)
          std::snprintf(buf, sizeof buf, "delivered as the events' trolley %d; first seen as trolley %d (%s%s%s)", d.id,
                        kt->id, skills::toString(kt->state), kt->reason.empty() ? "" : ": ", kt->reason.c_str());
        else
          std::snprintf(buf, sizeof buf, "delivered as the events' trolley %d", d.id);
        f.reason = buf;
        f.mission_id = d.id;
        f.first_seen = kt ? kt->first_seen : d.first_seen;
        f.collected_at = d.collected_at;
      }
    } else if (kt) {
      switch (kt->state) {
        case KnownTrolley::State::kFailed: f.fate = "failed"; break;
        case KnownTrolley::State::kHeld: f.fate = "held"; break;
        case KnownTrolley::State::kGone: f.fate = "gone"; break;
        case KnownTrolley::State::kCollected: f.fate = "missed_dock"; break;
        case KnownTrolley::State::kSeen: f.fate = "seen"; break;
      }
      f.reason = kt->reason;
      if (kt->state == KnownTrolley::State::kSeen && f.reason.empty()) f.reason = "not collected before the end";
      if (kt->state == KnownTrolley::State::kHeld)
        f.reason = "in the gripper when the mission ended (" + in.outcome + ")";
      if (kt->state == KnownTrolley::State::kCollected) {
        // Released where the mission held the dock to be, outside the dock:
        // its pose was off (the odometry's drift).
        char buf[160];
        if (moved[i].empty())
          std::snprintf(buf, sizeof buf, "released %.2f m from the dock's centre (its radius %.2f m)",
                        (w.now.position() - in.dock.position()).norm(), in.dock_radius);
        else
          std::snprintf(buf, sizeof buf, "released outside the dock (its radius %.2f m)", in.dock_radius);
        f.reason = buf;
      }
    } else {
      f.fate = "never_seen";
      f.reason = "the camera never confirmed it";
    }
    append(f.reason, moved[i]);
    if (w.cut_off) {
      f.fetchable = false;
      char buf[96];
      std::snprintf(buf, sizeof buf, "behind the door that closed at %.0f s", in.door_closed_at);
      append(f.reason, buf);
    } else if (!w.collected && !w.moves.empty() && !w.fetchable_where_left) {
      f.fetchable = false;
      append(f.reason, "moved to where the robot cannot fetch it");
    } else if (!f.fetchable && f.fate != "collected") {
      append(f.reason,
             in.dock_reachable ? "the robot cannot fetch it from its start" : "the robot cannot reach the dock");
    }
    if (kt && delivered_as[i] < 0) {
      f.first_seen = kt->first_seen;
      f.collected_at = kt->collected_at;
    }
    fates.push_back(f);
  }
  return fates;
}

}  // namespace trolleybot::apps
