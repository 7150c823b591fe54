#include "hw/sim/people.h"

#include <algorithm>
#include <cmath>

#include "common/errors.h"

namespace trolleybot::hw::sim {

namespace {
constexpr double kRouteClearance = 0.35;  // [m] a person's radius and a little
constexpr double kRouteResolution = 0.2;  // [m]
constexpr double kKeepAway = 4.0;         // [m] from the start and the dock, at first
}  // namespace

Crowd::Crowd(const World& world, const FaultOptions& options, uint64_t seed, const std::vector<Vec2>& keep_away)
    : options_(options), rng_(Rng::mix(seed, 0xfa0176)) {
  rebuild(world);
  std::vector<Vec2> starts;
  for (const Vec2& c : floor_) {
    bool far = true;
    for (const Vec2& k : keep_away) far = far && (c - k).norm() >= kKeepAway;
    if (far) starts.push_back(c);
  }
  if (starts.empty())
    throw InputError(world.source, "sim.faults.people: no reachable floor at least 4 m from the start and the dock");
  for (int i = 0; i < options_.people; ++i) {
    Person p;
    p.position = starts[static_cast<size_t>(rng_.uniformInt(0, static_cast<int>(starts.size()) - 1))];
    p.speed = rng_.uniform(options_.people_speed_min, options_.people_speed_max);
    people_.push_back(p);
  }
  for (Person& p : people_) newGoal(p, 0.0);
}

Crowd::~Crowd() = default;

void Crowd::rebuild(const World& world) {
  router_ = std::make_unique<GroundTruthRouter>(world, kRouteClearance, kRouteResolution);
  floor_ = router_->reachableCells(world.start.position());
  corridors_.clear();
  for (const Vec2& c : floor_)
    for (const GroundTruthRoom& r : world.rooms)
      if (r.kind == GroundTruthRoom::Kind::kCorridor && pointInPolygon(r.polygon, c)) {
        corridors_.push_back(c);
        break;
      }
  for (Person& p : people_) {  // the routes walked so far may pass where the world changed
    p.path.clear();
    p.next = 0;
  }
}

Vec2 Crowd::drawGoal() {
  const std::vector<Vec2>& from = !corridors_.empty() && rng_.bernoulli(0.8) ? corridors_ : floor_;
  return from[static_cast<size_t>(rng_.uniformInt(0, static_cast<int>(from.size()) - 1))];
}

void Crowd::newGoal(Person& p, double now, const std::vector<Polygon2>& away_from) {
  p.path.clear();
  p.next = 0;
  p.waiting_since = -1.0;
  if (floor_.empty()) return;
  // Giving way: a route whose first 1.5 m lead away from what was in the
  // way (someone who waited for a robot in a corridor walks off the other
  // way, not back into it); any route when none of the draws does.
  auto leadsAway = [&](const std::vector<Vec2>& route) {
    if (away_from.empty() || route.empty()) return true;
    Vec2 at = p.position;
    double left = 1.5;
    for (const Vec2& w : route) {
      const double n = (w - at).norm();
      if (n >= left) {
        at += (w - at) * (left / n);
        left = 0.0;
        break;
      }
      left -= n;
      at = w;
    }
    return clearance(at, away_from, 0.0) > clearance(p.position, away_from, 0.0);
  };
  std::vector<Vec2> fallback;
  for (int attempt = 0; attempt < 8 && p.path.empty(); ++attempt) {
    const Vec2 goal = drawGoal();
    if ((goal - p.position).norm() < 3.0) continue;
    std::vector<Vec2> route = router_->path(p.position, goal);  // empty when the goal lies beyond a closed door
    if (route.empty()) continue;
    if (leadsAway(route))
      p.path = std::move(route);
    else if (fallback.empty())
      fallback = std::move(route);
  }
  if (p.path.empty()) p.path = std::move(fallback);
  if (p.path.empty()) p.pause_until = now + 1.0;
}

double Crowd::clearance(const Vec2& at, const std::vector<Polygon2>& parts, double gap) {
  double d = 1e9;
  for (const Polygon2& part : parts) {
    const double edge = distanceToPolygonBoundary(part, at);
    d = std::min(d, pointInPolygon(part, at) ? -edge : edge);
  }
  return d - gap;
}

void Crowd::step(double now, double dt, const std::vector<Polygon2>& robot, const std::vector<Polygon2>& trolleys) {
  // Room to stand at `q`: the nearer of the robot (with its gap) and the
  // standing trolleys (with theirs).
  auto room = [&](const Vec2& q) { return std::min(clearance(q, robot, kGap), clearance(q, trolleys, kTrolleyGap)); };
  for (Person& p : people_) {
    const double here = room(p.position);
    if (here < kRadius) {
      // Too near (the robot stopped beside them, or a trolley was put down
      // over them): a step to where there is most room, whatever else.
      Vec2 best = p.position;
      double best_room = here;
      for (int k = 0; k < 8; ++k) {
        const double a = k * M_PI / 4;
        const Vec2 to = p.position + p.speed * dt * Vec2(std::cos(a), std::sin(a));
        const double r = room(to);
        if (r > best_room && router_->reachable(to)) {
          best_room = r;
          best = to;
        }
      }
      p.position = best;
    }
    if (now < p.pause_until) continue;
    if (p.next >= p.path.size()) {
      if (!p.path.empty()) {  // arrived: stand a while, then on to the next goal
        p.path.clear();
        p.next = 0;  // (a saved state's next waypoint lies within its path)
        p.pause_until = now + rng_.uniform(0.0, 4.0);
        continue;
      }
      newGoal(p, now);
      continue;
    }
    // Walk towards the next waypoint, through as many as this step reaches.
    Vec2 at = p.position;
    double left = p.speed * dt;
    size_t next = p.next;
    while (left > 1e-9 && next < p.path.size()) {
      const Vec2 d = p.path[next] - at;
      const double n = d.norm();
      if (n <= left) {
        at = p.path[next++];
        left -= n;
      } else {
        at += d * (left / n);
        left = 0.0;
      }
    }
    // A step that comes too near the robot or a trolley, and not away from
    // it, waits; after a while the person goes somewhere else.
    const double ahead = room(at);
    if (ahead < kRadius && ahead <= room(p.position)) {
      if (clearance(at, robot, kGap) < kRadius) ++waits_;
      if (p.waiting_since < 0.0) p.waiting_since = now;
      if (now - p.waiting_since >= kGiveWay) {
        std::vector<Polygon2> in_the_way = robot;
        in_the_way.insert(in_the_way.end(), trolleys.begin(), trolleys.end());
        newGoal(p, now, in_the_way);
      }
      continue;
    }
    p.waiting_since = -1.0;
    p.position = at;
    p.next = next;
  }
}

std::vector<Prism> Crowd::bodies() const {
  std::vector<Prism> out;
  out.reserve(people_.size());
  for (const Person& p : people_)
    out.push_back(Prism::cylinder(p.position, kRadius, 0.0, kHeight, PointClass::kPerson));
  return out;
}

void Crowd::save(ArchiveWriter& w) const {
  w.section("crowd");
  rng_.save(w);
  w.i64(waits_);
  w.u64(people_.size());
  for (const Person& p : people_) {
    w.vec2(p.position);
    w.f64(p.speed);
    w.u64(p.path.size());
    for (const Vec2& v : p.path) w.vec2(v);
    w.u64(p.next);
    w.f64(p.pause_until);
    w.f64(p.waiting_since);
  }
}

void Crowd::load(ArchiveReader& r) {
  r.section("crowd");
  rng_.load(r);
  waits_ = r.range("person waits", 0, INT64_MAX);
  const uint64_t n = r.count("people", 8);
  if (n != people_.size())
    r.fail(std::to_string(n) + " people saved, " + std::to_string(people_.size()) + " in sim.faults.people");
  for (Person& p : people_) {
    p.position = r.vec2("person position");
    p.speed = r.finite("person speed");
    const uint64_t k = r.count("person path", 16);
    p.path.clear();
    for (uint64_t i = 0; i < k; ++i) p.path.push_back(r.vec2("person waypoint"));
    p.next = static_cast<size_t>(r.range("person next waypoint", 0, static_cast<int64_t>(k)));
    p.pause_until = r.finite("person pause");
    p.waiting_since = r.finite("person waiting since");
  }
}

}  // namespace trolleybot::hw::sim
