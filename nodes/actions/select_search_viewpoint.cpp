// SelectSearchViewpoint: the next place to look from for trolleys that
// someone moved after they were seen (gone, docs/RELIABILITY.md) and that
// the mission has not found again. Such a trolley stands on floor the map
// already calls free, where no frontier takes the robot back; the 360°
// LiDAR turns it into an object proposal once it is within `range` and in
// line of sight. It stands, too, where the LiDAR has not seen the floor from
// near (occupancy.near_range) since the trolley went (KnownTrolley::gone_at)
// and `settle_time` more (someone may still be pushing it): on floor seen
// since, a trolley would have been hit and made a proposal.
// The viewpoints cover that floor (skills::searchViewpoints, computed on a
// worker when a trolley goes gone; none when it is all seen since: the
// search ends as `searched`, with nowhere left to look);
// each call gives the one not looked from yet that is cheapest by
// `distance from the robot + near_seen_weight × distance from where a gone
// trolley was seen`: a greedy tour that trades driving against the prior
// that someone who moves a trolley leaves it near where it stood. On office
// seed 1 (stop 49) the nearest-first order looked from 10 of 13 viewpoints
// in its 300 s and not from the room next door, where the trolley stood
// 3.7 m from where it had been seen. FAILURE when nothing
// is missing (no trolley gone, or as many confirmed since the search began
// as are gone, each seen by the LiDAR too: found again under a new id) or every viewpoint was looked
// from, or max_time after the search began. Trolleys confirmed between the going and the search count only if put
// on floor the map had seen bare (below): on office seed 6 two new ones were, and the moved one was never looked for. A
// gone trolley the LiDAR never saw (KnownTrolley::lidar_seen) is not looked for: more likely a false detection. The
// search (its viewpoints, those looked from, when it began) is the mission's (MissionContext::search): the journal
// carries it, and a resumed mission goes on with it. A gone trolley is found again, too, by one confirmed after it was
// last seen on floor the map had seen bare (KnownTrolley::Arrival::kPut, judged by the Executive): no search for it.

#include <algorithm>
#include <cstdio>
#include <limits>
#include <memory>
#include <utility>

#include "bt/builtin_nodes.h"
#include "nodes/node_support.h"
#include "skills/search_viewpoints.h"

namespace trolleybot::nodes {

namespace {

using bt::NodeStatus;
using skills::KnownTrolley;

/// A trolley, not a false detection: the LiDAR saw it too (or it is held or
/// delivered). With manipulation.gone_returns 0 (the camera alone) the
/// LiDAR is not asked, and every one counts.
bool aTrolley(const NodeServices& c, const KnownTrolley& k) {
  return k.lidar_seen || c.skills.manipulation.gone_returns <= 0 || k.state == KnownTrolley::State::kHeld ||
         k.state == KnownTrolley::State::kCollected;
}

/// The gone trolleys to look for: moved (the LiDAR saw them while the
/// camera did: not false detections), less those found again. A gone
/// trolley is found again by a trolley confirmed after it was last seen,
/// standing on floor the map had seen bare (KnownTrolley::Arrival::kPut:
/// someone put it there), one for each (office seed 8, stop 51: the moved
/// trolley found 13 s after it went, the 600 s search for it in vain). A
/// trolley new to the map does not count: on office seed 6 (stop 50) two
/// were confirmed between the going and the search, and the moved one was
/// never looked for. `put_for` gets the ids of the trolleys that did count.
std::vector<const KnownTrolley*> missingTrolleys(const NodeServices& c, std::vector<int>* put_for) {
  std::vector<const KnownTrolley*> gone, put;
  // Put there by the robot: a trolley it gave up is put down where it
  // stands, and seen again it may be a new one on floor seen bare (terminal
  // seed 2, stop 52: given up at 1085 s, confirmed anew 0.9 m off at 1697 s).
  auto putDownByUs = [&](const KnownTrolley& n) {
    for (const KnownTrolley& f : c.trolleys.trolleys())
      if (f.state == KnownTrolley::State::kFailed && (f.pose.position() - n.pose.position()).norm() < 1.5) return true;
    return false;
  };
  for (const KnownTrolley& k : c.trolleys.trolleys()) {
    if (k.state == KnownTrolley::State::kGone) {
      if (c.trolleys.corroborated(k)) gone.push_back(&k);
    } else if (k.arrival == KnownTrolley::Arrival::kPut && aTrolley(c, k) && !putDownByUs(k)) {
      put.push_back(&k);
    }
  }
  // Each put trolley, earliest first, finds the gone one last seen earliest
  // before it was first seen: a greedy matching, the largest there is
  // (those a later one can match include those an earlier one can).
  std::sort(gone.begin(), gone.end(), [](auto* a, auto* b) { return a->last_seen < b->last_seen; });
  std::sort(put.begin(), put.end(), [](auto* a, auto* b) { return a->first_seen < b->first_seen; });
  std::vector<char> found(gone.size(), 0);
  for (const KnownTrolley* p : put)
    for (size_t g = 0; g < gone.size() && gone[g]->last_seen < p->first_seen; ++g)
      if (!found[g]) {
        found[g] = 1;
        put_for->push_back(p->id);
        break;
      }
  std::vector<const KnownTrolley*> missing;
  for (size_t g = 0; g < gone.size(); ++g)
    if (!found[g]) missing.push_back(gone[g]);
  return missing;
}

class SelectSearchViewpoint : public bt::StatefulActionNode, WithContext {
 public:
  SelectSearchViewpoint(const std::string& name, const bt::NodeConfig& config, const ServicesPtr& c)
      : StatefulActionNode(name, config), WithContext(c) {}
  static bt::PortsList providedPorts() {
    bt::PortsList p = errorPorts("nothing_missing | searched (every viewpoint looked from)");
    p.insert(bt::OutputPort<Pose2>("goal", "the viewpoint, heading from the robot towards it (for NavigateToPose)"));
    p.insert(bt::InputPort<double>("range", "6.0",
                                   "[m] a trolley within this of a viewpoint, in line of sight, becomes a proposal"));
    p.insert(bt::InputPort<double>("near_seen_weight", "2.0",
                                   "metres of driving one metre nearer to where a gone trolley was seen is worth (0: "
                                   "the viewpoint nearest the robot first)"));
    p.insert(bt::InputPort<double>("settle_time", "30",
                                   "[s] someone moving a trolley may still be pushing it this long after it was found "
                                   "gone: floor seen from near only before then is searched too"));
    p.insert(bt::InputPort<double>("max_time", "300",
                                   "[s] a search ends this long after it began, viewpoints left or not (the mission "
                                   "has a time limit, and a trolley wrongly taken for gone is searched for in vain)"));
    return p;
  }
  static std::string loadCheck(const bt::NodeConfig& cfg, int) {
    const auto r = bt::builtin::literalPort<double>(cfg, "range");
    if (r && !(*r >= 1.0 && *r <= 50.0)) return "range must be in [1, 50] m, got " + cfg.ports.at("range");
    const auto t = bt::builtin::literalPort<double>(cfg, "max_time");
    if (t && !(*t >= 0.0 && *t <= 86400.0)) return "max_time must be in [0, 86400] s, got " + cfg.ports.at("max_time");
    const auto st = bt::builtin::literalPort<double>(cfg, "settle_time");
    if (st && !(*st >= 0.0 && *st <= 86400.0))
      return "settle_time must be in [0, 86400] s, got " + cfg.ports.at("settle_time");
    const auto w = bt::builtin::literalPort<double>(cfg, "near_seen_weight");
    if (w && !(*w >= 0.0 && *w <= 100.0))
      return "near_seen_weight must be in [0, 100], got " + cfg.ports.at("near_seen_weight");
    return "";
  }
  NodeStatus onStart() override {
    NodeServices& c = ctx(*this);
    clearError(*this);
    std::vector<int> put_for;
    const std::vector<const KnownTrolley*> missing_ones = missingTrolleys(c, &put_for);
    const int missing = static_cast<int>(missing_ones.size());
    // A round is planned for the moved trolleys gone so far, found again or not.
    const int gone = missing + static_cast<int>(put_for.size());
    TrolleySearch& s = c.search;
    const bool same_round = gone == s.planned_for;
    // Found since: any other trolley confirmed after the search began (it
    // looks where a trolley new to the map is rare by then), if a trolley
    // for the LiDAR too. A camera's false positive against a wall, confirmed
    // during the search, ended it on office seed 6 (stop 50), the moved
    // trolley not found.
    int found_since = 0;
    if (same_round)
      for (const KnownTrolley& k : c.trolleys.trolleys())
        found_since += k.state != KnownTrolley::State::kGone && k.first_seen > s.planned_at && aTrolley(c, k) &&
                       std::find(put_for.begin(), put_for.end(), k.id) == put_for.end();
    if (missing == 0 || found_since >= missing) {
      setError(*this, "nothing_missing",
               gone == 0      ? "no trolley is gone"
               : missing == 0 ? "every gone trolley was found again, put on floor the map had seen bare"
                              : "as many trolleys were confirmed since the search began");
      return NodeStatus::FAILURE;
    }
    s.missing = missing - found_since;
    if (same_round) return pick(c);
    // A trolley newly gone: plan the search over the map as it is now. The
    // search is the mission's only once its plan is in (a snapshot taken
    // meanwhile keeps the one before, and a resumed mission plans again).
    planning_for_ = gone;
    // Where to look: the floor the LiDAR has not seen from near since the
    // last of them went. Floor seen since would have shown a trolley moved
    // there before (a proposal); terminal seeds 1, 3, 9 and 10 (stop 53)
    // searched the whole explored floor for 600 s for moved trolleys
    // already delivered under new ids, every place of it seen since.
    planning_since_ = -std::numeric_limits<double>::infinity();
    for (const KnownTrolley* k : missing_ones)
      planning_since_ = std::max(planning_since_, k->gone_at >= 0.0 ? k->gone_at : k->last_seen);
    planning_since_ += requireInput<double>("settle_time");
    skills::SearchViewpointOptions o;
    o.range = requireInput<double>("range");
    auto band = std::make_shared<OccupancyGrid2D>(c.mapper.map().band);
    auto look_for = std::make_shared<std::vector<uint8_t>>(c.mapper.notSeenNearSince(planning_since_, *band));
    if (!c.workers) return planned(c, skills::searchViewpoints(*band, c.inputs.area, o, nullptr, *look_for));
    ticket_ = c.workers->submit<std::vector<Vec2>>(c.skills.workers.selection_per_period,
                                                   [band, look_for, area = c.inputs.area, o](WorkMeter& m) {
                                                     return skills::searchViewpoints(*band, area, o, &m, *look_for);
                                                   });
    return NodeStatus::RUNNING;
  }
  NodeStatus onRunning() override {
    if (!ticket_.due()) return NodeStatus::RUNNING;
    return planned(ctx(*this), ticket_.take());
  }
  void onHalted() override { ticket_.cancelAndWait(); }  // a plan cut short is planned again next time

 private:
  NodeStatus planned(NodeServices& c, std::vector<Vec2> viewpoints) {
    TrolleySearch& s = c.search;
    s.planned_for = planning_for_;
    s.planned_at = c.now;  // the search begins with its plan
    s.viewpoints = std::move(viewpoints);
    s.looked.assign(s.viewpoints.size(), 0);
    char buf[240];
    if (s.viewpoints.empty()) {
      std::snprintf(buf, sizeof buf,
                    "%d trolley(s) gone and not found again, and the LiDAR has seen all the floor from near since "
                    "%.1f s: nowhere left to search (found again under a new id, or taken out of reach)",
                    s.missing, planning_since_);
      setError(*this, "searched", buf);
      c.log(buf);
      return NodeStatus::FAILURE;
    }
    std::snprintf(buf, sizeof buf,
                  "%d trolley(s) gone and not found again: searching from %zu viewpoints the floor not seen from "
                  "near since %.1f s",
                  s.missing, s.viewpoints.size(), planning_since_);
    c.log(buf);
    return pick(c);
  }
  NodeStatus pick(NodeServices& c) {
    TrolleySearch& s = c.search;
    const double max_time = requireInput<double>("max_time");
    if (c.now - s.planned_at > max_time) {
      int looked = 0;
      for (char l : s.looked) looked += l;
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    "searched for %.0f s from %d of %zu viewpoints: %d gone trolley(s) not found again", max_time,
                    looked, s.viewpoints.size(), s.missing);
      setError(*this, "searched", buf);
      c.log(buf);
      return NodeStatus::FAILURE;
    }
    const Vec2 robot = c.state.pose.position();
    const double weight = requireInput<double>("near_seen_weight");
    std::vector<Vec2> seen_at;  // where the gone trolleys looked for were seen
    std::vector<int> put_for;
    for (const KnownTrolley* k : missingTrolleys(c, &put_for)) seen_at.push_back(k->pose.position());
    int best = -1;
    double best_cost = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < s.viewpoints.size(); ++i) {
      if (s.looked[i]) continue;
      const double d = (s.viewpoints[i] - robot).norm();
      if (d < 1.0) {
        s.looked[i] = 1;  // standing there now
        continue;
      }
      double near = seen_at.empty() ? 0.0 : std::numeric_limits<double>::infinity();
      for (const Vec2& g : seen_at) near = std::min(near, (s.viewpoints[i] - g).norm());
      const double cost = d + weight * near;
      if (cost < best_cost) {
        best_cost = cost;
        best = static_cast<int>(i);
      }
    }
    if (best < 0) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "searched from all %zu viewpoints: %d gone trolley(s) not found again",
                    s.viewpoints.size(), s.missing);
      setError(*this, "searched", buf);
      c.log(buf);
      return NodeStatus::FAILURE;
    }
    s.looked[static_cast<size_t>(best)] = 1;
    const Vec2 v = s.viewpoints[static_cast<size_t>(best)];
    setOutput("goal", Pose2{v.x(), v.y(), std::atan2(v.y() - robot.y(), v.x() - robot.x())});
    return NodeStatus::SUCCESS;
  }
  int planning_for_ = -1;        ///< the gone count of the plan on the worker
  double planning_since_ = 0.0;  ///< [s] its floor: not seen from near since then
  Workers::Ticket<std::vector<Vec2>> ticket_;
};

}  // namespace

void registerSelectSearchViewpoint(bt::BehaviorTreeFactory& f, const ServicesPtr& c) {
  addNode<SelectSearchViewpoint>(
      f, "SelectSearchViewpoint", bt::NodeType::ACTION,
      "the next place to look from for trolleys someone moved and the mission has not found again", c);
}

}  // namespace trolleybot::nodes
