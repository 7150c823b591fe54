#pragma once
/// People walking through a simulated building (sim.faults.people): what a
/// robot in an airport terminal meets all day. Each is a LiDAR-visible
/// cylinder (0.25 m radius, 1.75 m tall, PointClass::kPerson) that walks at
/// its own speed from one random reachable place to the next along a
/// ground-truth route (GroundTruthRouter, kept to the middle of the floor),
/// pauses there, and goes on. Goals lie on the corridors' and halls' floor
/// four times in five where the world names its rooms. Nobody steps within
/// `kGap` of the robot or its load, or of where they will be in a second
/// (the simulator passes both): a person waits for the robot, steps back
/// from it when nearer than that (the robot stopped beside them), and after
/// `kGiveWay` of waiting turns to another goal, one whose route leads
/// away from the robot if one can be found. Nobody walks into a
/// standing trolley either (within `kTrolleyGap`; routes do not know
/// them): they wait and turn the same way. Someone inside any of these
/// shapes (a trolley put down over them) steps out of it first. Deterministic: a function of
/// the world, the options, the seed and the robot's poses.

#include <cstdint>
#include <memory>
#include <vector>

#include "common/geometry.h"
#include "hw/sim/faults.h"
#include "hw/sim/rng.h"
#include "hw/sim/route.h"
#include "hw/sim/world.h"

namespace trolleybot::hw::sim {

struct Person {
  Vec2 position{0.0, 0.0};
  double speed = 1.0;           ///< [m/s] while walking
  std::vector<Vec2> path;       ///< waypoints to the current goal
  size_t next = 0;              ///< the waypoint walked to
  double pause_until = 0.0;     ///< [s] standing at a goal until then
  double waiting_since = -1.0;  ///< [s] waiting for the robot since then (-1: not waiting)
};

class Crowd {
 public:
  static constexpr double kRadius = 0.25;      ///< [m]
  static constexpr double kHeight = 1.75;      ///< [m]
  static constexpr double kGap = 0.3;          ///< [m] kept between a person and the robot's body or load
  static constexpr double kGiveWay = 3.0;      ///< [s] of waiting before a person turns to another goal
  static constexpr double kTrolleyGap = 0.05;  ///< [m] kept from a standing trolley

  /// `options.people` people, each placed at least 4 m from every point of
  /// `keep_away` (the robot's start, the dock). Throws InputError when the
  /// world has no floor for them.
  Crowd(const World& world, const FaultOptions& options, uint64_t seed, const std::vector<Vec2>& keep_away);
  Crowd(const Crowd&) = delete;
  Crowd& operator=(const Crowd&) = delete;
  ~Crowd();

  /// Moves everyone on by `dt` at simulated time `now`; `robot` is the
  /// robot's body and load now, `trolleys` the footprints of the trolleys
  /// standing on the floor.
  void step(double now, double dt, const std::vector<Polygon2>& robot, const std::vector<Polygon2>& trolleys = {});
  /// The world changed (a door closed): routes on it from now on.
  void rebuild(const World& world);
  /// Everyone as a solid, for the ray caster and the collision test.
  std::vector<Prism> bodies() const;
  const std::vector<Person>& people() const { return people_; }
  /// Control steps someone spent waiting for the robot.
  long waits() const { return waits_; }
  /// Everyone's state and the random stream (the journal). load() expects
  /// a crowd built from the same world, options and seed (its routes on the
  /// world as it is then: rebuild() first after a door closed).
  void save(ArchiveWriter& w) const;
  void load(ArchiveReader& r);

 private:
  /// A new goal and a route to it for `p` (stands still a second when none
  /// is found); when giving way, one whose route leads away from
  /// `away_from` if any of the draws does.
  void newGoal(Person& p, double now, const std::vector<Polygon2>& away_from = {});
  Vec2 drawGoal();
  /// [m] from `at` to the nearest of `parts` less `gap` (negative inside
  /// one: by how far): where a person may stand is where this is at least
  /// the person's radius.
  static double clearance(const Vec2& at, const std::vector<Polygon2>& parts, double gap);

  FaultOptions options_;
  Rng rng_;
  std::unique_ptr<GroundTruthRouter> router_;
  std::vector<Vec2> floor_, corridors_;  ///< reachable cell centres; of those, the ones in corridors
  std::vector<Person> people_;
  long waits_ = 0;
};

}  // namespace trolleybot::hw::sim
