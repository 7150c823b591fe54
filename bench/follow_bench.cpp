// The NMPC path follower against a pure-pursuit baseline in the simulator:
// Hybrid A* paths between random poses on each world's ground truth, each
// driven by both controllers at the control rate (20 Hz), the command applied
// by this loop as the executive will. Per world and controller: goals reached
// (within 0.2 m / 0.1 rad; `within`: 0.2 m whatever the heading, as pure
// pursuit does not control the final heading), RMS and worst cross-track
// error, time to goal, collisions.
//
//   build/bench/follow_bench [--paths N] [--world SUBSTRING] [--debug] [--trace N] [--pursuit-trace]
//
//   build/bench/follow_bench [--paths N] [--data DIR] [--world SUBSTRING]
//   --debug prints why a follower run ended early; --trace K its state every K control periods.

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include "hw/sim/floor_grid.h"
#include "hw/sim/simulator.h"
#include "hw/sim/world_io.h"
#include "skills/control/path_follower.h"

using namespace trolleybot;

namespace {

/// Pure pursuit (Coulter 1992) on the same path, direction segment by
/// segment: the wheel angle that puts the rear axle on the point one
/// look-ahead away; the speed from the follower's profile rule (slow in
/// curves and before stops).
class PurePursuit {
 public:
  PurePursuit(const skills::VehicleGeometry& v, const std::vector<skills::PathPose>& path) : v_(v), path_(path) {
    ends_ = skills::directionSegmentEnds(path_);
    s_.assign(path_.size(), 0.0);
    for (size_t i = 1; i < path_.size(); ++i)
      s_[i] = s_[i - 1] + (path_[i].pose.position() - path_[i - 1].pose.position()).norm();
  }
  std::string where() const {
    return "segment " + std::to_string(seg_) + "/" + std::to_string(ends_.size()) + " at " + std::to_string(near_) +
           "/" + std::to_string(ends_[seg_]) + " goal " + std::to_string(path_.back().pose.x) + "," +
           std::to_string(path_.back().pose.y);
  }
  bool reached(const Pose2& p, double speed) const {
    const Pose2& g = path_.back().pose;
    return seg_ + 1 == ends_.size() && (g.position() - p.position()).norm() < 0.2 &&
           std::abs(std::remainder(g.yaw - p.yaw, 2 * M_PI)) < 0.1 && std::abs(speed) < 0.05;
  }
  skills::ControlCommand update(const Pose2& p, double speed, double* cross_track) {
    const size_t end = ends_[seg_];
    // Nearest point ahead on the segment.
    double best = 1e9;
    for (size_t i = near_; i <= end; ++i) {
      const double d = (path_[i].pose.position() - p.position()).norm();
      if (d < best) {
        best = d;
        near_ = i;
      }
    }
    *cross_track = best;
    // Along the path (past the segment's end the distance to it grows again).
    const double to_end = s_[end] - s_[near_];
    if (seg_ + 1 < ends_.size() && to_end < 0.15 && std::abs(speed) < 0.05) ++seg_;
    const bool rev = path_[std::min(path_.size() - 1, near_ + 1)].reverse;
    const double lookahead = 0.6;
    size_t t = near_;
    while (t < ends_[seg_] && (path_[t].pose.position() - p.position()).norm() < lookahead) ++t;
    const Vec2 local = p.inverseTransform(path_[t].pose.position());
    const double l2 = std::max(1e-6, local.squaredNorm());
    // The arc through the target tangent to the body's x axis: its curvature
    // is tan(steer)/L in either direction of travel.
    const double curvature = 2.0 * local.y() / l2;
    const double steer = std::clamp(std::atan(curvature * v_.wheelbase), -v_.max_steer, v_.max_steer);
    double v = rev ? 0.5 : 1.5;
    v = std::min(v, std::sqrt(0.5 / std::max(1e-6, std::abs(curvature))));
    v = std::min(v, std::sqrt(2.0 * 0.8 * (s_[ends_[seg_]] - s_[near_])));
    return {rev ? -v : v, steer};
  }

 private:
  skills::VehicleGeometry v_;
  std::vector<skills::PathPose> path_;
  std::vector<size_t> ends_;
  std::vector<double> s_;  // arc length
  size_t seg_ = 0, near_ = 0;
};

struct Stats {
  int runs = 0, reached = 0, at_position = 0, collisions = 0;
  std::vector<double> rms, worst, seconds;
};

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int main(int argc, char** argv) {
  int paths = 8;
  std::string data = TROLLEYBOT_SHARED_DATA;
  std::string only;            // a substring of the worlds to run
  bool debug = false;          // --debug: why an NMPC run ended short
  int trace = 0;               // --trace N: the NMPC's state every N control periods
  bool pursuit_trace = false;  // --pursuit-trace: pure pursuit's state every 10 periods
  for (int i = 1; i < argc; ++i) {
    const bool has_value = i + 1 < argc;
    if (!std::strcmp(argv[i], "--debug")) {
      debug = true;
    } else if (!std::strcmp(argv[i], "--pursuit-trace")) {
      pursuit_trace = true;
    } else if (has_value && !std::strcmp(argv[i], "--paths")) {
      paths = std::atoi(argv[++i]);
    } else if (has_value && !std::strcmp(argv[i], "--data")) {
      data = argv[++i];
    } else if (has_value && !std::strcmp(argv[i], "--world")) {
      only = argv[++i];
    } else if (has_value && !std::strcmp(argv[i], "--trace")) {
      trace = std::atoi(argv[++i]);
    } else {
      std::fprintf(stderr,
                   "follow_bench: unknown option '%s' (--paths N, --data DIR, --world SUBSTRING, --debug, --trace N, "
                   "--pursuit-trace)\n",
                   argv[i]);
      return 2;
    }
  }
  std::vector<std::string> worlds{"gen:office?seed=1&trolleys=0", "gen:terminal?seed=1&trolleys=0"};
  for (const char* plan : {"office_a_furnitures.png", "lab_ipa_furnitures.png"}) {
    const std::string p = data + "/floorplans/ipa/" + plan;
    if (std::filesystem::exists(p)) worlds.push_back(p + "?resolution=0.05");
  }
  std::printf("%-40s %-13s %8s %8s %10s %10s %10s %10s\n", "world", "controller", "reached", "within", "rms cte",
              "max cte", "median s", "collisions");
  for (const std::string& spec : worlds) {
    if (spec.find(only) == std::string::npos) continue;
    const hw::sim::World world = hw::sim::loadWorld(spec);
    hw::sim::SimOptions so;
    so.lidar.rows = 8;  // scans are not used here
    so.lidar.cols = 64;
    const skills::VehicleGeometry v = skills::vehicleGeometryOf(so.robot.base);
    const skills::HybridAStar planner(hw::sim::blockingGrid(world, so.robot.base, 0.05, false), v);
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> ux(world.bounds_min.x(), world.bounds_max.x()),
        uy(world.bounds_min.y(), world.bounds_max.y()), uyaw(-M_PI, M_PI);
    Stats nmpc, pp;
    int planned = 0;
    for (int attempt = 0; planned < paths && attempt < 20 * paths; ++attempt) {
      Pose2 a{ux(rng), uy(rng), uyaw(rng)}, b{ux(rng), uy(rng), uyaw(rng)};
      if (planner.footprintClearance(a) < 0.3 || planner.footprintClearance(b) < 0.3) continue;
      if ((a.position() - b.position()).norm() < 3.0) continue;
      const skills::PlanResult plan = planner.plan(a, b);
      if (!plan.found()) continue;
      ++planned;
      for (int which = 0; which < 2; ++which) {
        hw::sim::World w = world;
        w.start = a;
        hw::sim::Simulator sim(w, so, 1);
        skills::PathFollower follower(v, skills::nmpcOptionsFor(so.robot.base));
        follower.setPath(plan.path);
        PurePursuit pursuit(v, plan.path);
        Stats& st = which == 0 ? nmpc : pp;
        double sum = 0.0, worst = 0.0;
        int n = 0;
        bool reached = false;
        const int steps = static_cast<int>(4.0 * plan.length / 0.5 * so.control_rate) + 400;
        for (int i = 0; i < steps; ++i) {
          double cte = 0.0;
          skills::ControlCommand c;
          if (which == 0) {
            const skills::FollowResult r = follower.update({sim.pose(), sim.speed(), sim.baseState().steer});
            if (r.status == skills::FollowResult::Status::kReached) reached = true;
            if (r.status != skills::FollowResult::Status::kFollowing) {
              if (!reached && debug)
                std::fprintf(stderr, "nmpc ended %s after %.1f s: %s (remaining %.2f m)\n", skills::toString(r.status),
                             n / so.control_rate, r.reason.c_str(), r.remaining);
              break;
            }
            c = r.command;
            cte = r.cross_track;
            if (trace > 0 && i % trace == 0)
              std::fprintf(
                  stderr,
                  "t=%.0f pose=(%.2f,%.2f,%.2f) v=%.2f st=%.2f prog=%.2f rem=%.2f cte=%.3f cmd=(%.2f,%.2f) %s\n",
                  i / so.control_rate, sim.pose().x, sim.pose().y, sim.pose().yaw, sim.speed(), sim.baseState().steer,
                  r.progress, r.remaining, r.cross_track, c.speed, c.steer, skills::toString(r.controller));
          } else {
            if (pursuit.reached(sim.pose(), sim.speed())) {
              reached = true;
              break;
            }
            c = pursuit.update(sim.pose(), sim.speed(), &cte);
            if (pursuit_trace && i % 10 == 0)
              std::fprintf(stderr, "pp t=%.1f pose=(%.2f,%.2f,%.2f) v=%.2f st=%.2f cte=%.3f cmd=(%.2f,%.2f) %s\n",
                           i / so.control_rate, sim.pose().x, sim.pose().y, sim.pose().yaw, sim.speed(),
                           sim.baseState().steer, cte, c.speed, c.steer, pursuit.where().c_str());
          }
          sim.command({c.speed, c.steer});
          sim.step();
          sum += cte * cte;
          worst = std::max(worst, cte);
          ++n;
        }
        if (!reached && which == 0 && debug && n == steps)
          std::fprintf(stderr, "nmpc ran out of time after %.1f s at (%.2f,%.2f,%.2f), path %.1f m\n",
                       n / so.control_rate, sim.pose().x, sim.pose().y, sim.pose().yaw, plan.length);
        ++st.runs;
        st.reached += reached;
        st.at_position += (sim.pose().position() - b.position()).norm() < 0.2;
        st.collisions += static_cast<int>(sim.collisions().size());
        st.rms.push_back(n ? std::sqrt(sum / n) : 0.0);
        st.worst.push_back(worst);
        if (reached) st.seconds.push_back(n / so.control_rate);
      }
    }
    for (const auto& [name, st] : {std::pair<const char*, const Stats*>{"nmpc", &nmpc}, {"pure_pursuit", &pp}}) {
      char reached[32], within[32];
      std::snprintf(reached, sizeof reached, "%d/%d", st->reached, st->runs);
      std::snprintf(within, sizeof within, "%d/%d", st->at_position, st->runs);
      std::printf("%-40s %-13s %8s %8s %10.3f %10.3f %10.1f %10d\n",
                  std::filesystem::path(spec).filename().string().substr(0, 40).c_str(), name, reached, within,
                  median(st->rms),
                  st->worst.empty() ? std::nan("") : *std::max_element(st->worst.begin(), st->worst.end()),
                  median(st->seconds), st->collisions);
      std::fflush(stdout);
    }
  }
  return 0;
}
