#include "hw/sim/simulator.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/errors.h"
#include "common/text.h"
#include "hw/sim/floor_grid.h"
#include "hw/sim/trolley_model.h"

namespace trolleybot::hw::sim {

namespace {
constexpr double kMaxSubstep = 0.01;  // [s] at 1.5 m/s the base moves at most 1.5 cm between checks
}

Simulator::Simulator(World world, SimOptions options, uint64_t seed)
    : world_(std::make_unique<World>(std::move(world))),
      options_(options),
      seed_(seed),
      lidar_(options.lidar, options.robot.lidar),
      camera_rng_(Rng::mix(seed, 0xca3e7a)),
      jump_rng_(Rng::mix(seed, 0xfa0170)),
      burst_rng_(Rng::mix(seed, 0xfa0171)),
      frozen_rng_(Rng::mix(seed, 0xfa0172)),
      phantom_rng_(Rng::mix(seed, 0xfa0173)),
      grasp_rng_(Rng::mix(seed, 0xfa0174)),
      slip_rng_(Rng::mix(seed, 0xfa0175)),
      door_rng_(Rng::mix(seed, 0xfa0177)),
      move_rng_(Rng::mix(seed, 0xfa0178)) {
  std::string why;
  if (!options_.isValid(&why)) throw InputError("sim options", why);
  // The LiDAR must fit under every ceiling the robot may drive under.
  const double sensor = options_.robot.lidar.height;
  auto checkCeiling = [&](double h, const std::string& which) {
    if (!(h > sensor))
      throw InputError(world_->source, which + " (" + fixed(h, 2) + " m) is not above the LiDAR (mounted at " +
                                           fixed(sensor, 2) + " m, robot.lidar.mount_height)");
  };
  checkCeiling(world_->default_ceiling, "the ceiling");
  for (size_t i = 0; i < world_->ceiling_regions.size(); ++i)
    checkCeiling(world_->ceiling_regions[i].height, "the ceiling of region " + std::to_string(i));
  caster_ = std::make_unique<RayCaster>(*world_, 1.0);
  coverage_ = std::make_unique<CoverageTracker>(*world_, options_.coverage_resolution);
  for (const auto& t : world_->trolleys) trolleys_.push_back({t.pose, false, false});
  first_seen_.assign(trolleys_.size(), -1.0);
  moved_.assign(trolleys_.size(), false);
  const FaultOptions& f = options_.faults;
  if (f.door_close_time >= 0.0 && world_->doors.empty())
    throw InputError(world_->source,
                     "sim.faults.door_close_time: the world names no doorways (generated worlds do; a world file "
                     "lists them under doors:)");
  if (f.people > 0)
    crowd_ = std::make_unique<Crowd>(*world_, f, seed,
                                     std::vector<Vec2>{world_->start.position(), world_->dock.pose.position()});
  refreshMovable();
  base_.pose = world_->start;
  CollisionEvent hit;
  if (collidesAt(base_.pose, &hit)) {
    throw InputError(world_->source, std::string("the start pose collides with ") + withArticle(toString(hit.with)));
  }
  steps_per_scan_ = std::max(1, static_cast<int>(std::lround(options_.control_rate / options_.lidar_rate)));
  odometry_on_ = f.odometry_drift > 0.0 || f.yaw_drift != 0.0 || f.jump_time >= 0.0;
  if (f.lidar_burst_interval > 0.0) drawBurst(0.0);
  trajectory_.push_back(base_.pose);
  takeScan();
}

void Simulator::refreshMovable() {
  std::vector<Prism> parts;
  for (size_t i = 0; i < trolleys_.size(); ++i) {
    if (trolleys_[i].collected) continue;
    auto p = TrolleyModel::parts(trolleys_[i].pose, static_cast<int>(i));
    parts.insert(parts.end(), p.begin(), p.end());
  }
  if (crowd_) {
    const std::vector<Prism> people = crowd_->bodies();
    parts.insert(parts.end(), people.begin(), people.end());
  }
  caster_->setMovable(std::move(parts));
}

int Simulator::collectedCount() const {
  return static_cast<int>(std::count_if(trolleys_.begin(), trolleys_.end(), [](const auto& t) { return t.collected; }));
}

bool Simulator::trolleyFits(int i, const Pose2& pose) const {
  const Polygon2 fp = TrolleyModel::footprint(pose);
  if (convexPolygonsOverlap(fp, transformPolygon(base_.pose, options_.robot.base.footprint()))) return false;
  PointClass with = PointClass::kNone;
  int trolley = -1;
  return !partsTouch({fp}, std::numeric_limits<double>::infinity(), i, &with, &trolley);
}

bool Simulator::partsTouch(const std::vector<Polygon2>& parts, double top, int skip, PointClass* with,
                           int* trolley) const {
  Vec2 lo = parts[0][0], hi = parts[0][0];
  for (const auto& part : parts)
    for (const auto& v : part) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
  std::vector<const Prism*> candidates;
  caster_->query(lo, hi, &candidates);
  for (const Prism* p : candidates) {
    if (p->trolley >= 0) continue;  // trolleys collide with their solid footprint below
    if (p->z_min >= top || p->z_max <= 0.02) continue;
    for (const auto& part : parts) {
      const bool overlap = p->shape == Prism::Shape::kCylinder ? convexPolygonIntersectsDisc(part, p->center, p->radius)
                                                               : convexPolygonsOverlap(part, p->footprint());
      if (overlap) {
        *with = p->label;
        *trolley = -1;
        return true;
      }
    }
  }
  for (size_t i = 0; i < trolleys_.size(); ++i) {
    if (trolleys_[i].collected || static_cast<int>(i) == skip) continue;
    const Polygon2 fp = TrolleyModel::footprint(trolleys_[i].pose);
    for (const auto& part : parts)
      if (convexPolygonsOverlap(part, fp)) {
        *with = PointClass::kTrolley;
        *trolley = static_cast<int>(i);
        return true;
      }
  }
  return false;
}

Vec2 Simulator::gripperPoint() const { return base_.pose.transform({options_.robot.gripper.offset, 0.0}); }

std::vector<Polygon2> Simulator::bodyAt(const Pose2& base_pose) const {
  std::vector<Polygon2> body{transformPolygon(base_pose, options_.robot.base.footprint())};
  if (held_ >= 0) body.push_back(TrolleyModel::footprint(base_pose.compose(held_offset_)));
  return body;
}

bool Simulator::collidesAt(const Pose2& base_pose, CollisionEvent* what) const {
  const std::vector<Polygon2> body = bodyAt(base_pose);
  PointClass with = PointClass::kNone;
  int trolley = -1;
  if (!partsTouch(body, options_.robot.base.body_height, held_, &with, &trolley)) return false;
  if (what) *what = {clock_.now(), base_pose, with, trolley};
  return true;
}

BaseState Simulator::propagate(const BaseState& s, const Command& cmd, double dt) const {
  const BaseOptions& b = options_.robot.base;
  BaseState n = s;
  const double v_cmd = std::clamp(cmd.v, -b.max_reverse_speed, b.max_speed);
  const double steer_cmd = std::clamp(cmd.steer, -b.max_steer, b.max_steer);
  const bool speeding_up = v_cmd * s.v >= 0.0 && std::abs(v_cmd) > std::abs(s.v);
  const double dv_max = (speeding_up ? b.max_accel : b.max_decel) * dt;
  n.v = s.v + std::clamp(v_cmd - s.v, -dv_max, dv_max);
  n.steer = s.steer + std::clamp(steer_cmd - s.steer, -b.max_steer_rate * dt, b.max_steer_rate * dt);
  const double v = 0.5 * (s.v + n.v);
  const double yaw_mid = s.pose.yaw + 0.5 * v * std::tan(n.steer) / b.wheelbase * dt;
  n.pose.x = s.pose.x + v * std::cos(yaw_mid) * dt;
  n.pose.y = s.pose.y + v * std::sin(yaw_mid) * dt;
  n.pose.yaw = wrapAngle(s.pose.yaw + v * std::tan(n.steer) / b.wheelbase * dt);
  return n;
}

void Simulator::integrate(double dt) {
  const Pose2 before = base_.pose;
  const int n = std::max(1, static_cast<int>(std::ceil(dt / kMaxSubstep)));
  const double h = dt / n;
  for (int i = 0; i < n; ++i) {
    BaseState next = propagate(base_, command_, h);
    CollisionEvent hit;
    if (!collidesAt(next.pose, &hit)) {
      base_ = next;
      in_contact_ = false;
      continue;
    }
    // Bisect the substep for the last contact-free state and stop there.
    double lo = 0.0, hi = 1.0;
    BaseState best = base_;
    for (int k = 0; k < 10; ++k) {
      const double mid = 0.5 * (lo + hi);
      BaseState trial = propagate(base_, command_, h * mid);
      if (collidesAt(trial.pose)) {
        hi = mid;
      } else {
        lo = mid;
        best = trial;
      }
    }
    base_ = best;
    base_.v = 0.0;
    if (!in_contact_) collisions_.push_back(hit);  // one event per contact, not per pushing step
    in_contact_ = true;
    break;
  }
  if (held_ >= 0) {
    trolleys_[held_].pose = base_.pose.compose(held_offset_);
    refreshMovable();
  }
  if (odometry_on_) drift_.advance(options_.faults, before, base_.pose, dt);
}

void Simulator::step() {
  integrate(1.0 / options_.control_rate);
  finishStep();
}

bool Simulator::stepTo(const Pose2& pose) {
  const double dt = 1.0 / options_.control_rate;
  const bool free = pose.isFinite() && !collidesAt(pose);
  if (free && odometry_on_) drift_.advance(options_.faults, base_.pose, pose, dt);
  if (free) {
    base_.v = (pose.position() - base_.pose.position()).norm() / dt;
    base_.pose = pose;
    if (held_ >= 0) {
      trolleys_[held_].pose = base_.pose.compose(held_offset_);
      refreshMovable();
    }
  } else {
    base_.v = 0.0;
  }
  finishStep();
  return free;
}

void Simulator::finishStep() {
  clock_.advance(1.0 / options_.control_rate);
  ++steps_;
  trajectory_.push_back(base_.pose);
  stepWorld();
  stepFaults();
  if (steps_ % steps_per_scan_ == 0) takeScan();
}

void Simulator::stepWorld() {
  const FaultOptions& f = options_.faults;
  const double now = clock_.now();
  bool changed = false;
  if (crowd_) {
    // People keep clear of the robot and of where it will be in a second.
    std::vector<Polygon2> keep = bodyAt(base_.pose);
    if (std::abs(base_.v) > 0.05) {
      const double ahead = base_.v * 1.0;
      const Pose2 soon{base_.pose.x + ahead * std::cos(base_.pose.yaw), base_.pose.y + ahead * std::sin(base_.pose.yaw),
                       base_.pose.yaw};
      const std::vector<Polygon2> later = bodyAt(soon);
      keep.insert(keep.end(), later.begin(), later.end());
    }
    // ... and walk around the trolleys standing on the floor.
    std::vector<Polygon2> standing;
    for (const TrolleyState& t : trolleys_)
      if (!t.held && !t.collected) standing.push_back(TrolleyModel::footprint(t.pose));
    crowd_->step(now, 1.0 / options_.control_rate, keep, standing);
    fault_counts_.person_waits = crowd_->waits();
    changed = true;
  }
  if (f.door_close_time >= 0.0 && now >= f.door_close_time && fault_counts_.door_closed_at < 0.0 &&
      fault_counts_.door_note.empty())
    closeDoor();
  if (f.trolleys_moved > static_cast<int>(fault_counts_.moves.size()))
    for (size_t i = 0; i < trolleys_.size(); ++i) {
      const TrolleyState& t = trolleys_[i];
      if (moved_[i] || first_seen_[i] < 0.0 || t.held || t.collected || now < first_seen_[i] + f.move_delay) continue;
      if ((t.pose.position() - base_.pose.position()).norm() < 3.0) continue;  // not under the robot's nose
      moved_[i] = true;  // tried once: a trolley with no open floor near it stays
      changed = moveTrolley(static_cast<int>(i)) || changed;
      if (f.trolleys_moved <= static_cast<int>(fault_counts_.moves.size())) break;
    }
  if (changed) refreshMovable();
}

const GroundTruthRouter& Simulator::baseRouter() {
  if (!router_) router_ = std::make_unique<GroundTruthRouter>(*world_, 0.5 * options_.robot.base.width + 0.05, 0.2);
  return *router_;
}

void Simulator::closeDoor() {
  // The doors in a random order; the first that is 3 m from the robot, free
  // of the robot, trolleys and people, and leaves the robot a way to the
  // dock, preferring one that cuts some of the floor off.
  std::vector<int> order(world_->doors.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  for (size_t i = order.size(); i > 1; --i)
    std::swap(order[i - 1], order[static_cast<size_t>(door_rng_.uniformInt(0, static_cast<int>(i) - 1))]);
  constexpr double kCell = 0.1;
  const FloorGrid open(*world_, kCell, false);
  const Vec2 robot = base_.pose.position(), dock = world_->dock.pose.position();
  const auto countOf = [](const std::vector<uint8_t>& mask) { return std::count(mask.begin(), mask.end(), 1); };
  const long before = countOf(open.componentOf(robot));
  const std::vector<Polygon2> body = bodyAt(base_.pose);
  int chosen = -1;
  long best_cut = -1;
  std::vector<uint8_t> chosen_reach;  ///< the robot's floor with the chosen door closed
  for (int d : order) {
    const Doorway& door = world_->doors[static_cast<size_t>(d)];
    if (distanceToSegment(robot, {door.a, door.b}) < 3.0) continue;
    const Prism solid = door.closed();
    const Polygon2 fp = solid.footprint();
    bool blocked = false;
    for (const Polygon2& part : body) blocked = blocked || convexPolygonsOverlap(part, fp);
    for (const TrolleyState& t : trolleys_)
      blocked = blocked || (!t.collected && convexPolygonsOverlap(TrolleyModel::footprint(t.pose), fp));
    if (crowd_)
      for (const Person& p : crowd_->people())
        blocked = blocked || convexPolygonIntersectsDisc(fp, p.position, Crowd::kRadius);
    if (blocked) continue;
    FloorGrid closed = open;
    closed.occupy(fp);
    const std::vector<uint8_t> reach = closed.componentOf(robot);
    const int dock_cell = closed.cellIndex(dock);
    if (dock_cell < 0 || !reach[static_cast<size_t>(dock_cell)]) continue;  // it would shut the robot out of the dock
    const long cut = before - countOf(reach);
    if (cut > best_cut + 100) {  // 1 m² more cut off
      best_cut = cut;
      chosen = d;
      chosen_reach = reach;
    }
  }
  if (chosen < 0) {
    fault_counts_.door_note = "no door could close: each was within 3 m of the robot, blocked, or the dock's only way";
    return;
  }
  const Doorway& door = world_->doors[static_cast<size_t>(chosen)];
  for (size_t i = 0; i < trolleys_.size(); ++i) {
    const int c = open.cellIndex(trolleys_[i].pose.position());  // the same raster, one door less
    if (!trolleys_[i].collected && (c < 0 || !chosen_reach[static_cast<size_t>(c)]))
      fault_counts_.trolleys_cut_off.push_back(static_cast<int>(i));
  }
  // The world's solids change: the caster (which points into them) and the routes are built again.
  world_->solids.push_back(door.closed());
  caster_ = std::make_unique<RayCaster>(*world_, 1.0);
  router_.reset();
  if (crowd_) crowd_->rebuild(*world_);
  fault_counts_.door_closed_at = clock_.now();
  fault_counts_.door = chosen;
}

bool Simulator::moveTrolley(int i) {
  TrolleyState& t = trolleys_[static_cast<size_t>(i)];
  const GroundTruthRouter& router = baseRouter();
  const BaseOptions& base = options_.robot.base;
  const double lane = 2.0;  // [m] of free floor behind the handle, for the approach
  const std::vector<Polygon2> body = bodyAt(base_.pose);
  for (int attempt = 0; attempt < 60; ++attempt) {
    const double r = move_rng_.uniform(3.0, 12.0), a = move_rng_.uniform(-M_PI, M_PI);
    const Pose2 to{t.pose.x + r * std::cos(a), t.pose.y + r * std::sin(a), move_rng_.uniform(-M_PI, M_PI)};
    if (to.x < world_->bounds_min.x() || to.y < world_->bounds_min.y() || to.x > world_->bounds_max.x() ||
        to.y > world_->bounds_max.y())
      continue;
    // Not onto the dock or the way the robot takes to put a load on it.
    if ((to.position() - world_->dock.pose.position()).norm() < world_->dock.radius + 2.5) continue;
    // Open floor: the trolley, half a metre around it and its approach lane touch nothing below the body's top.
    const Polygon2 room =
        transformPolygon(to, rectanglePolygon({-TrolleyModel::kLength / 2 - lane, -TrolleyModel::kWidth / 2 - 0.5},
                                              {TrolleyModel::kLength / 2 + 0.5, TrolleyModel::kWidth / 2 + 0.5}));
    PointClass with = PointClass::kNone;
    int other = -1;
    if (partsTouch({room}, base.body_height, i, &with, &other) || !trolleyFits(i, to)) continue;
    bool near_robot = false;
    for (const Polygon2& part : body) near_robot = near_robot || convexPolygonsOverlap(part, room);
    if (near_robot) continue;
    const Vec2 pre = to.transform({-TrolleyModel::kLength / 2 - 1.2, 0.0});
    if (!router.reachable(pre) || router.path(base_.pose.position(), pre).empty()) continue;
    fault_counts_.moves.push_back({i, clock_.now(), t.pose, to});
    t.pose = to;
    return true;
  }
  return false;
}

void Simulator::stepFaults() {
  const FaultOptions& f = options_.faults;
  const double now = clock_.now();
  if (f.jump_time >= 0.0 && !fault_counts_.jumped && now >= f.jump_time) {
    const double angle = jump_rng_.uniform(-M_PI, M_PI);
    const double sign = jump_rng_.bernoulli(0.5) ? 1.0 : -1.0;
    drift_.jump(base_.pose, f.jump_distance, angle, sign * f.jump_yaw * M_PI / 180.0);
    fault_counts_.jumped = true;
  }
  if (held_ >= 0 && f.slip_interval > 0.0 && now >= slip_at_) {
    // It rolls on ahead of the gripper, where there is room (else it stays put).
    TrolleyState& t = trolleys_[held_];
    t.held = false;
    const int slipped = held_;
    held_ = -1;
    const Pose2 at = t.pose;
    const Vec2 ahead = at.position() + 0.6 * Vec2(std::cos(base_.pose.yaw), std::sin(base_.pose.yaw));
    const Pose2 rolled{ahead.x(), ahead.y(), at.yaw};
    if (trolleyFits(slipped, rolled)) t.pose = rolled;
    refreshMovable();
    ++fault_counts_.slips;
  }
}

void Simulator::drawBurst(double after) {
  const FaultOptions& f = options_.faults;
  burst_start_ = after - f.lidar_burst_interval * std::log(1.0 - burst_rng_.uniform());
  burst_end_ = burst_start_ + burst_rng_.uniform(f.lidar_burst_min, f.lidar_burst_max);
}

void Simulator::takeScan() {
  const FaultOptions& f = options_.faults;
  const double now = clock_.now();
  if (f.lidar_burst_interval > 0.0) {
    while (now >= burst_end_) drawBurst(burst_end_);  // the next burst, after a gap from the end of this one
    if (now >= burst_start_) {
      // Lost: the mission gets nothing, and nothing counts as seen.
      if (!scan_lost_last_) ++fault_counts_.bursts;
      ++fault_counts_.frames_dropped;
      scan_lost_last_ = true;
      ++scans_;
      return;
    }
    scan_lost_last_ = false;
  }
  if (f.lidar_frozen_rate > 0.0 && last_frame_ && frozen_rng_.bernoulli(f.lidar_frozen_rate)) {
    // A frozen driver: the previous frame's points again, stamped now, at
    // the pose the odometry reports now. Nothing new is seen.
    Scan again = *last_frame_;
    again.stamp = now;
    const Pose2 sensor = lidar_.sensorPose(base_.pose);
    again.sensor_pose = odometry_on_ ? drift_.reported(sensor) : sensor;
    ++fault_counts_.frames_frozen;
    const Pose2& was = last_frame_->sensor_pose;
    if ((again.sensor_pose.position() - was.position()).norm() > 1e-6 ||
        std::abs(wrapAngle(again.sensor_pose.yaw - was.yaw)) > 1e-6)
      ++fault_counts_.frames_frozen_moved;
    ++scans_;
    frozen_ = std::move(again);
    scan_pending_ = true;
    return;
  }
  frozen_.reset();
  auto scan = std::make_unique<SimScan>(
      lidar_.scan(*caster_, base_.pose, clock_.now(), Rng::mix(seed_, static_cast<uint64_t>(scans_))));
  ++scans_;
  const Pose2 sensor = scan->scan.sensor_pose;
  // The coverage's line of sight comes with the scan (the same rays).
  if (options_.coverage_range > 0.0) {
    std::vector<float> reach = scan->horizontal_reach;
    for (float& r : reach) r = std::min(r, static_cast<float>(options_.coverage_range));
    coverage_->observeReaches(sensor.position(), sensor.yaw, reach, clock_.now());
  } else {
    coverage_->observeReaches(sensor.position(), sensor.yaw, scan->horizontal_reach, clock_.now());
  }
  if (odometry_on_) scan->scan.sensor_pose = drift_.reported(scan->scan.sensor_pose);
  if (f.lidar_frozen_rate > 0.0) last_frame_ = scan->scan;
  last_scan_ = std::move(scan);
  scan_pending_ = true;
}

std::optional<Scan> Simulator::pollScan() {
  if (!scan_pending_ || !last_scan_) return std::nullopt;
  scan_pending_ = false;
  if (frozen_) return *frozen_;
  return last_scan_->scan;
}

SimScan Simulator::scanFrom(const Pose2& base_pose) const {
  return lidar_.scan(*caster_, base_pose, clock_.now(), Rng::mix(seed_, 0x5ca1ab1e));
}

std::vector<TrolleyDetection> Simulator::detections() {
  std::vector<TrolleyDetection> out;
  const CameraModel& cam = options_.robot.camera;
  const CameraOptions& errors = options_.camera;
  const Vec2 origin = gripperPoint();
  const double z0 = cam.mount_height;
  std::vector<RayInterval> iv;
  std::vector<CeilingSpan> cs;
  for (size_t i = 0; i < trolleys_.size(); ++i) {
    const auto& t = trolleys_[i];
    if (t.collected || static_cast<int>(i) == held_) continue;
    const Vec2 rel = t.pose.position() - origin;
    const double dist = rel.norm();
    if (dist > cam.range || dist < 1e-6) continue;
    const double bearing = wrapAngle(std::atan2(rel.y(), rel.x()) - base_.pose.yaw);
    if (std::abs(bearing) > cam.horizontal_fov / 2) continue;
    // Line of sight to the basket centre, passing through this trolley's own parts.
    const Vec2 dir = rel / dist;
    caster_->intervals(origin, dir, dist, &iv);
    caster_->ceilingSpans(origin, dir, dist, &cs);
    const double slope = (0.5 - z0) / dist;
    const RayHit hit = RayCaster::firstHit(iv, cs, z0, slope, dist, static_cast<int>(i));
    if (hit.hit && hit.distance < dist - 1e-6) continue;
    if (errors.miss_rate > 0.0 && camera_rng_.bernoulli(errors.miss_rate)) continue;
    TrolleyDetection d;
    d.pose = {t.pose.x + errors.position_noise * camera_rng_.gaussian(),
              t.pose.y + errors.position_noise * camera_rng_.gaussian(),
              wrapAngle(t.pose.yaw + errors.heading_noise * camera_rng_.gaussian())};
    d.range = dist;
    d.bearing = bearing;
    out.push_back(d);
    if (first_seen_[i] < 0.0) first_seen_[i] = clock_.now();
  }
  if (std::optional<TrolleyDetection> phantom = falsePositive()) out.push_back(*phantom);
  // In the frame of the odometry the mission reads (the camera is on the robot).
  if (odometry_on_)
    for (TrolleyDetection& d : out) d.pose = drift_.error().compose(d.pose);
  return out;
}

std::optional<DockSighting> Simulator::dockSighting() {
  const CameraOptions& c = options_.camera;
  if (c.dock_marker_height <= 0.0) return std::nullopt;
  const CameraModel& cam = options_.robot.camera;
  const Vec2 origin = gripperPoint();
  const Vec2 rel = world_->dock.pose.position() - origin;
  const double dist = rel.norm();
  if (dist > c.dock_marker_range || dist < 1e-6) return std::nullopt;
  if (std::abs(wrapAngle(std::atan2(rel.y(), rel.x()) - base_.pose.yaw)) > cam.horizontal_fov / 2) return std::nullopt;
  // The marker is a plate (0.3 m), not a point: seen when the lines of
  // sight to at least three of its centre and four edges are clear of
  // whatever stands in them (walls, ceilings, people, other trolleys). A
  // held trolley is passed through: its basket is open wire right in front
  // of the camera, whose slats hide a line of sight but not the plate.
  constexpr double kHalfPlate = 0.15;
  const Vec2 side = Vec2(-rel.y(), rel.x()) / dist;
  int clear = 0;
  std::vector<RayInterval> iv;
  std::vector<CeilingSpan> cs;
  for (const auto& [lateral, up] :
       {std::pair{0.0, 0.0}, {kHalfPlate, 0.0}, {-kHalfPlate, 0.0}, {0.0, kHalfPlate}, {0.0, -kHalfPlate}}) {
    const Vec2 to = rel + lateral * side;
    const double d = to.norm();
    caster_->intervals(origin, to / d, d, &iv);
    caster_->ceilingSpans(origin, to / d, d, &cs);
    const double slope = (c.dock_marker_height + up - cam.mount_height) / d;
    const RayHit hit = RayCaster::firstHit(iv, cs, cam.mount_height, slope, d, held_);
    clear += !(hit.hit && hit.distance < d - 1e-6);
  }
  if (clear < 3) return std::nullopt;
  // Its noise from a stream of its own, drawn afresh from the seed and the
  // step: nothing to journal, and no other stream's draws move.
  Rng rng(Rng::mix(seed_ ^ 0xd0c3a11e5ULL, static_cast<uint64_t>(steps_)));
  const Pose2 truth = base_.pose.inverse().compose(world_->dock.pose);
  DockSighting s;
  s.dock_in_base = {truth.x + c.position_noise * rng.gaussian(), truth.y + c.position_noise * rng.gaussian(),
                    wrapAngle(truth.yaw + c.heading_noise * rng.gaussian())};
  s.range = dist;
  return s;
}

std::optional<TrolleyDetection> Simulator::falsePositive() {
  const double p = options_.faults.camera_false_positive;
  if (p <= 0.0 || !phantom_rng_.bernoulli(p)) return std::nullopt;
  // Somewhere on the floor in view, short of the first thing the ray meets.
  const CameraModel& cam = options_.robot.camera;
  const double bearing = phantom_rng_.uniform(-cam.horizontal_fov / 2, cam.horizontal_fov / 2);
  const double yaw = phantom_rng_.uniform(-M_PI, M_PI);
  double range = phantom_rng_.uniform(1.0, cam.range);
  const Vec2 origin = gripperPoint();
  const double a = base_.pose.yaw + bearing;
  const Vec2 dir(std::cos(a), std::sin(a));
  std::vector<RayInterval> iv;
  std::vector<CeilingSpan> cs;
  caster_->intervals(origin, dir, range, &iv);
  caster_->ceilingSpans(origin, dir, range, &cs);
  const RayHit hit = RayCaster::firstHit(iv, cs, cam.mount_height, (0.5 - cam.mount_height) / range, range, -1);
  if (hit.hit) range = hit.distance - 0.5;
  if (range < 1.0) return std::nullopt;
  ++fault_counts_.false_positives;
  TrolleyDetection d;
  const Vec2 at = origin + range * dir;
  d.pose = {at.x(), at.y(), yaw};
  d.range = range;
  d.bearing = bearing;
  return d;
}

GraspResult Simulator::grasp() {
  if (held_ >= 0) return {false, "already holding a trolley"};
  const Vec2 g = gripperPoint();
  int best = -1;
  double best_d = 1e18;
  for (size_t i = 0; i < trolleys_.size(); ++i) {
    if (trolleys_[i].collected) continue;
    const double d = (TrolleyModel::handlePose(trolleys_[i].pose).position() - g).norm();
    if (d < best_d) {
      best_d = d;
      best = static_cast<int>(i);
    }
  }
  if (best < 0) return {false, "no trolley in the world"};
  const Pose2 handle = TrolleyModel::handlePose(trolleys_[best].pose);
  const double yaw_err = std::abs(wrapAngle(base_.pose.yaw - handle.yaw));
  if (best_d > options_.robot.gripper.position_tolerance) {
    return {false, "nearest handle is " + std::to_string(best_d) + " m from the gripper (tolerance " +
                       std::to_string(options_.robot.gripper.position_tolerance) + " m)"};
  }
  if (yaw_err > options_.robot.gripper.heading_tolerance) {
    return {false, "heading error " + std::to_string(yaw_err) + " rad exceeds tolerance " +
                       std::to_string(options_.robot.gripper.heading_tolerance) + " rad"};
  }
  if (options_.faults.grasp_failure > 0.0 && grasp_rng_.bernoulli(options_.faults.grasp_failure)) {
    ++fault_counts_.grasps_failed;
    return {false, "the gripper closed but lost the handle (injected fault)"};
  }
  held_ = best;
  trolleys_[best].held = true;
  if (options_.faults.slip_interval > 0.0)
    slip_at_ = clock_.now() - options_.faults.slip_interval * std::log(1.0 - slip_rng_.uniform());
  // Pose of the trolley in the base frame, kept rigid while held.
  const Vec2 p = base_.pose.inverseTransform(trolleys_[best].pose.position());
  held_offset_ = {p.x(), p.y(), wrapAngle(trolleys_[best].pose.yaw - base_.pose.yaw)};
  return {true, ""};
}

bool Simulator::release() {
  if (held_ < 0) return false;
  TrolleyState& t = trolleys_[held_];
  t.held = false;
  if ((t.pose.position() - world_->dock.pose.position()).norm() <= world_->dock.radius) t.collected = true;
  held_ = -1;
  refreshMovable();
  return true;
}

namespace {
void savePoses(ArchiveWriter& w, const std::vector<Pose2>& v) {
  w.u64(v.size());
  for (const Pose2& p : v) w.pose(p);
}
std::vector<Pose2> loadPoses(ArchiveReader& r, const char* what) {
  const uint64_t n = r.count(what, 24);
  std::vector<Pose2> v;
  v.reserve(n);
  for (uint64_t i = 0; i < n; ++i) v.push_back(r.pose(what));
  return v;
}
}  // namespace

void Simulator::saveState(ArchiveWriter& w) const {
  w.section("simulator");
  w.u64(seed_);
  w.str(world_->source);
  w.u64(trolleys_.size());
  w.u64(world_->doors.size());
  w.i32(options_.faults.people);
  w.f64(clock_.now());
  w.i64(steps_);
  w.i64(scans_);
  w.pose(base_.pose);
  w.f64(base_.v);
  w.f64(base_.steer);
  w.f64(command_.v);
  w.f64(command_.steer);
  for (const TrolleyState& t : trolleys_) {
    w.pose(t.pose);
    w.boolean(t.held);
    w.boolean(t.collected);
  }
  w.i32(held_);
  w.pose(held_offset_);
  w.u64(collisions_.size());
  for (const CollisionEvent& e : collisions_) {
    w.f64(e.stamp);
    w.pose(e.pose);
    w.u8(static_cast<uint8_t>(e.with));
    w.i32(e.trolley);
  }
  w.boolean(in_contact_);
  savePoses(w, trajectory_);
  w.section("random streams");
  for (const Rng* rng : {&camera_rng_, &jump_rng_, &burst_rng_, &frozen_rng_, &phantom_rng_, &grasp_rng_, &slip_rng_,
                         &door_rng_, &move_rng_})
    rng->save(w);
  w.section("faults");
  w.pods(first_seen_);
  std::vector<uint8_t> moved(moved_.begin(), moved_.end());
  w.pods(moved);
  drift_.save(w);
  w.boolean(odometry_on_);  // a restarted odometry reports its own frame, drift or not
  w.f64(burst_start_);
  w.f64(burst_end_);
  w.boolean(scan_lost_last_);
  w.f64(slip_at_);
  const FaultCounts& f = fault_counts_;
  for (int v : {f.frames_dropped, f.bursts, f.frames_frozen, f.frames_frozen_moved, f.false_positives, f.grasps_failed,
                f.slips})
    w.i32(v);
  w.boolean(f.jumped);
  w.f64(f.door_closed_at);
  w.i32(f.door);
  w.str(f.door_note);
  w.pods(f.trolleys_cut_off);
  w.u64(f.moves.size());
  for (const FaultCounts::Move& m : f.moves) {
    w.i32(m.trolley);
    w.f64(m.t);
    w.pose(m.from);
    w.pose(m.to);
  }
  w.i64(f.person_waits);
  coverage_->save(w);
  w.boolean(crowd_ != nullptr);
  if (crowd_) crowd_->save(w);
}

void Simulator::loadState(ArchiveReader& r) {
  r.section("simulator");
  const uint64_t seed = r.u64("seed");
  if (seed != seed_)
    r.fail("saved with seed " + std::to_string(seed) + ", this simulator has " + std::to_string(seed_));
  const std::string source = r.str("world");
  if (source != world_->source) r.fail("saved in the world '" + source + "', this one is '" + world_->source + "'");
  const uint64_t n_trolleys = r.u64("trolley count"), n_doors = r.u64("door count");
  if (n_trolleys != trolleys_.size() || n_doors != world_->doors.size())
    r.fail("saved with " + std::to_string(n_trolleys) + " trolleys and " + std::to_string(n_doors) +
           " doors, the world has " + std::to_string(trolleys_.size()) + " and " +
           std::to_string(world_->doors.size()));
  if (r.i32("people") != options_.faults.people) r.fail("saved with another sim.faults.people");
  const double t = r.finite("clock");
  if (t < 0.0) r.fail("a negative clock");
  clock_.set(t);
  steps_ = r.range("steps", 0, INT64_MAX);
  scans_ = r.range("scans", 0, INT64_MAX);
  base_.pose = r.pose("base pose");
  base_.v = r.finite("base speed");
  base_.steer = r.finite("base steering");
  command_.v = r.finite("command speed");
  command_.steer = r.finite("command steering");
  for (TrolleyState& tr : trolleys_) {
    tr.pose = r.pose("trolley pose");
    tr.held = r.boolean("trolley held");
    tr.collected = r.boolean("trolley collected");
  }
  held_ = r.i32("held trolley");
  if (held_ < -1 || held_ >= static_cast<int>(trolleys_.size()) || (held_ >= 0 && !trolleys_[held_].held))
    r.fail("the held trolley " + std::to_string(held_) + " is not one of the world's held trolleys");
  held_offset_ = r.pose("held offset");
  const uint64_t n_coll = r.count("collisions", 37);
  collisions_.clear();
  for (uint64_t i = 0; i < n_coll; ++i) {
    CollisionEvent e;
    e.stamp = r.finite("collision time");
    e.pose = r.pose("collision pose");
    const uint8_t with = r.u8("collision class");
    if (with > static_cast<uint8_t>(PointClass::kPerson)) r.fail("an unknown collision class");
    e.with = static_cast<PointClass>(with);
    e.trolley = r.i32("collision trolley");
    collisions_.push_back(e);
  }
  in_contact_ = r.boolean("in contact");
  trajectory_ = loadPoses(r, "trajectory");
  r.section("random streams");
  for (Rng* rng : {&camera_rng_, &jump_rng_, &burst_rng_, &frozen_rng_, &phantom_rng_, &grasp_rng_, &slip_rng_,
                   &door_rng_, &move_rng_})
    rng->load(r);
  r.section("faults");
  first_seen_ = r.pods<double>("first seen");
  const std::vector<uint8_t> moved = r.pods<uint8_t>("moved");
  if (first_seen_.size() != trolleys_.size() || moved.size() != trolleys_.size())
    r.fail("per-trolley fault state for another number of trolleys");
  moved_.assign(moved.begin(), moved.end());
  drift_.load(r);
  odometry_on_ = r.boolean("odometry on");
  burst_start_ = r.f64("burst start");
  burst_end_ = r.f64("burst end");
  scan_lost_last_ = r.boolean("scan lost");
  slip_at_ = r.f64("slip time");
  FaultCounts f;
  for (int* v : {&f.frames_dropped, &f.bursts, &f.frames_frozen, &f.frames_frozen_moved, &f.false_positives,
                 &f.grasps_failed, &f.slips})
    *v = r.i32("fault count");
  f.jumped = r.boolean("jumped");
  f.door_closed_at = r.f64("door closed at");
  f.door = r.i32("door");
  if (f.door < -1 || f.door >= static_cast<int>(world_->doors.size())) r.fail("no such door");
  if (f.door >= 0 && fault_counts_.door >= 0) r.fail("the door closed already in this simulator");
  f.door_note = r.str("door note");
  f.trolleys_cut_off = r.pods<int>("trolleys cut off");
  const uint64_t n_moves = r.count("moves", 60);
  for (uint64_t i = 0; i < n_moves; ++i) {
    FaultCounts::Move m;
    m.trolley = r.i32("moved trolley");
    m.t = r.finite("move time");
    m.from = r.pose("moved from");
    m.to = r.pose("moved to");
    f.moves.push_back(m);
  }
  f.person_waits = r.range("person waits", 0, INT64_MAX);
  fault_counts_ = f;
  coverage_->load(r);
  if (f.door >= 0) {  // the world as it is with the door closed
    world_->solids.push_back(world_->doors[static_cast<size_t>(f.door)].closed());
    caster_ = std::make_unique<RayCaster>(*world_, 1.0);
    router_.reset();
    if (crowd_) crowd_->rebuild(*world_);
  }
  const bool crowd = r.boolean("crowd");
  if (crowd != (crowd_ != nullptr)) r.fail("saved with another sim.faults.people");
  if (crowd_) crowd_->load(r);
  refreshMovable();
  frozen_.reset();
  last_frame_.reset();
  scan_pending_ = false;
  last_scan_ = std::make_unique<SimScan>(scanFrom(base_.pose));
}

}  // namespace trolleybot::hw::sim
