#include "nodes/localizer.h"

#include <chrono>
#include <cmath>
#include <cstdio>

#include <Eigen/Eigenvalues>

namespace trolleybot::nodes {

namespace {
world_model::ScanMatchOptions matchOptions(const world_model::LocalizationOptions& o) {
  world_model::ScanMatchOptions m;
  m.search_xy = o.search_xy;
  m.search_yaw = o.search_yaw_deg * M_PI / 180.0;
  m.sigma = o.sigma;
  m.min_inliers = o.min_inliers;
  return m;
}

/// The re-alignment's search: wider, on a coarser grid (the fine stage
/// refines it as for every match).
world_model::ScanMatchOptions wideOptions(const world_model::LocalizationOptions& o) {
  world_model::ScanMatchOptions m = matchOptions(o);
  m.search_xy = o.realign_xy;
  m.search_yaw = o.realign_yaw_deg * M_PI / 180.0;
  m.step_xy = 0.1;
  m.step_yaw = 0.5 * M_PI / 180.0;
  return m;
}
/// Two corrections that agree within half the dead band (min_offset,
/// min_offset_deg): one alone may be a wrong match.
bool agree(const Pose2& a, const Pose2& b, const world_model::LocalizationOptions& o) {
  return (a.position() - b.position()).norm() < 0.5 * o.min_offset &&
         std::abs(wrapAngle(a.yaw - b.yaw)) < 0.5 * o.min_offset_deg * M_PI / 180.0;
}

/// `g` of the way from `from` to `to`, in each of x, y and the heading.
Pose2 partWay(const Pose2& from, const Pose2& to, double g) {
  return {from.x + g * (to.x - from.x), from.y + g * (to.y - from.y),
          wrapAngle(from.yaw + g * wrapAngle(to.yaw - from.yaw))};
}

world_model::NdtOptions ndtOptions(const world_model::LocalizationOptions& o) {
  world_model::NdtOptions n;
  n.resolution = o.ndt_resolution;
  return n;
}
}  // namespace

Localizer::Localizer(const world_model::LocalizationOptions& options)
    : options_(options),
      matcher_(matchOptions(options)),
      wide_(wideOptions(options)),
      whole_(wideOptions(options)),
      ndt_(ndtOptions(options)),
      lost_(options.lost_scans) {}

void Localizer::beginRealignment(const Pose2& prior, const Pose2& odom, bool keep_prior) {
  correction_ = prior.compose(odom.inverse());
  realign_keeps_prior_ = keep_prior;
  field_scans_ = -1;  // the wide matcher's field, built anew about the prior
  pending_.reset();
  dock_far_run_ = 0;  // their poses are in the odometry's frame before the restart
  realign_left_ = options_.realign_scans;
  realign_failure_.clear();
  stats_.realign.clear();
  stats_.realign_scans = 0;
}

bool Localizer::observe(Scan* scan, const world_model::HybridMap& map) {
  const Pose2 odom = scan->sensor_pose;
  if (realign_left_ > 0) {
    scan->sensor_pose = correct(odom);
    if (!odom.isFinite()) return false;
    const auto t0 = std::chrono::steady_clock::now();
    // While re-aligning, field_scans_ is the wide matcher's field; the
    // usual matcher builds its own once the re-alignment has ended.
    if (field_scans_ != map.scans) {
      wide_.setMap(map.walls, correct(odom).position(), options_.field_radius + options_.realign_xy);
      field_scans_ = map.scans;
    }
    ++stats_.realign_scans;
    const world_model::ScanMatch m = wide_.match(*scan, correct(odom));
    stats_.match_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    if (m.ok && m.constrained_x && m.constrained_y) {
      realigned(m.pose, odom, scan, false);
      return true;
    }
    char buf[160];
    std::snprintf(buf, sizeof buf, "score %.2f, %.0f %% of %d returns near a wall", m.score, 100.0 * m.inliers,
                  m.points);
    std::string why = !m.ok ? m.why + " (" + buf + ")"
                            : std::string("the scan does not fix the pose ") +
                                  (m.constrained_x ? "along y" : "along x") + " (" + buf + ")";
    // Not near the journal's pose: anywhere in the map, if only one place fits.
    if (options_.realign_global) {
      const auto t1 = std::chrono::steady_clock::now();
      std::string global_why;
      const std::optional<Pose2> found = realignGlobally(*scan, map, &global_why);
      stats_.match_ms.push_back(
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1).count());
      if (found) {
        realigned(*found, odom, scan, true);
        return true;
      }
      why += "; the whole map: " + global_why;
    }
    stats_.last_rejection = why;
    if (--realign_left_ == 0 && realign_keeps_prior_) {
      // The prior is good to a period's driving (an odometry jump): it stays.
      stats_.realign = "kept";
      endRealignment(odom, scan->stamp);
    } else if (realign_left_ == 0) {
      field_scans_ = -1;
      stats_.realign = "failed";
      realign_failure_ = "cannot re-align the restarted odometry with the saved map within " +
                         std::to_string(options_.realign_scans) + " scans: " + why;
    }
    return false;
  }
  // The odometry's steps grow what it can have drifted since the last fix;
  // a step no base drives between two scans is a jump of its own, all of it.
  if (odom.isFinite()) {
    if (last_odom_) {
      const double step = (odom.position() - last_odom_->position()).norm();
      const double turn = std::abs(wrapAngle(odom.yaw - last_odom_->yaw));
      const double dt = std::max(0.0, scan->stamp - last_stamp_);
      // [m/s] beyond the base's 1.5 m/s: the odometry jumped (a
      // relocalisation), and may have turned with it by up to kJumpYaw.
      constexpr double kJumpSpeed = 1.8, kJumpYaw = 5.0 * M_PI / 180.0;
      const bool jump = step > kJumpSpeed * std::max(dt, 0.05);
      drift_budget_ += jump ? step : options_.max_drift * step;
      yaw_budget_ += (jump ? kJumpYaw + turn : 0.0) + options_.max_yaw_drift_deg * M_PI / 180.0 * dt / 60.0;
    }
    last_odom_ = odom;
    last_stamp_ = scan->stamp;
  }
  if (options_.enabled && odom.isFinite() && map.scans >= options_.min_map_scans) {
    // The correlative search (wide, on the walls layer) every `every`
    // scans while the tracking is not holding the pose: before it starts
    // (its first match confirms the pose the tracking starts from) and
    // after it lost the walls. Not beside it: its own fit is off by up to
    // a cell (see world_model/ndt_map.h) and would pull against it.
    if ((scans_++ % options_.every) == 0 && (!options_.track || lost_ > 0)) matchScan(*scan, odom, map);
    if (options_.track) trackScan(*scan, odom, map);
  }
  scan->sensor_pose = correct(odom);
  return true;
}

bool Localizer::sightDock(const Pose2& dock_in_base, const Pose2& dock, const Pose2& odom) {
  if (!options_.enabled || !options_.dock_marker || realign_left_ > 0 || !odom.isFinite() || !dock_in_base.isFinite())
    return false;
  // Where the marker puts the base, and the correction that would put it there.
  const Pose2 base = dock.compose(dock_in_base.inverse());
  const Pose2 held = correct(odom);
  const double offset = (base.position() - held.position()).norm();
  // The mean of the run of far sightings: the dock in the odometry's frame.
  auto farMean = [this]() {
    const double n = dock_far_run_;
    return Pose2{dock_far_sum_[0] / n, dock_far_sum_[1] / n, std::atan2(dock_far_sum_[3], dock_far_sum_[2])};
  };
  if (offset > options_.dock_max_offset) {
    // The dock where the odometry has it, sighting after sighting while
    // the robot moves: the marker, not a wrong detection. (Not the
    // correction itself: the camera's heading noise swings it about the
    // map's origin, 0.45 m a sighting at 15 m.) The heading within 7°: the
    // camera's 1.7° noise, three sigmas, between two sightings.
    const Pose2 seen = odom.compose(dock_in_base);
    bool agrees = false;
    if (dock_far_run_ > 0) {
      const Pose2 mean = farMean();
      agrees = (seen.position() - mean.position()).norm() <= options_.dock_jump_agree &&
               std::abs(wrapAngle(seen.yaw - mean.yaw)) <= 7.0 * M_PI / 180.0;
    }
    if (!agrees) {
      dock_far_run_ = 0;
      for (double& v : dock_far_sum_) v = 0.0;
    }
    ++dock_far_run_;
    dock_far_sum_[0] += seen.x;
    dock_far_sum_[1] += seen.y;
    dock_far_sum_[2] += std::cos(seen.yaw);
    dock_far_sum_[3] += std::sin(seen.yaw);
    if (options_.dock_jump_after <= 0 || dock_far_run_ < options_.dock_jump_after) {
      ++stats_.dock_refused;
      char buf[160];
      std::snprintf(buf, sizeof buf, "the dock's marker puts the robot %.2f m from its pose (more than %.2f m)", offset,
                    options_.dock_max_offset);
      stats_.last_rejection = buf;
      return false;
    }
    // To the pose their mean gives: the dock, in the map, where they put it.
    correction_ = dock.compose(farMean().inverse());
    ++stats_.dock_jumps;
  } else {
    correction_ = partWay(correction_, base.compose(odom.inverse()), options_.dock_gain);
  }
  dock_far_run_ = 0;
  ++stats_.dock_sightings;
  stats_.dock_largest_offset = std::max(stats_.dock_largest_offset, offset);
  pending_.reset();
  pending_jump_.reset();
  lost_ = 0;  // the pose is known: the tracking goes on from it
  fixed();
  return true;
}

void Localizer::realigned(const Pose2& pose, const Pose2& odom, Scan* scan, bool global) {
  // Where the robot is: the pose found, the scan's sensor there.
  const Pose2 before = correct(odom);
  correction_ = pose.compose(odom.inverse());
  const Pose2 after = correct(odom);
  stats_.realign = "done";
  stats_.realign_global = global;
  stats_.realign_offset = (after.position() - before.position()).norm();
  stats_.realign_offset_deg = std::abs(wrapAngle(after.yaw - before.yaw)) * 180.0 / M_PI;
  endRealignment(odom, scan->stamp);
  scan->sensor_pose = after;
}

void Localizer::endRealignment(const Pose2& odom, double stamp) {
  realign_left_ = 0;
  field_scans_ = -1;
  lost_ = 0;  // the pose is known: the tracking resumes from it
  fixed();
  // The drift budget counts the odometry's steps from here, not the jump
  // (or the restart) the re-alignment took out.
  last_odom_ = odom;
  last_stamp_ = stamp;
}

bool Localizer::withinBudget(const Pose2& target, std::string* why) const {
  if (!has_fix_) return true;  // nothing fixed the pose yet: the search's window alone bounds it
  const double dxy = (target.position() - correction_.position()).norm();
  const double dyaw = std::abs(wrapAngle(target.yaw - correction_.yaw));
  const double xy_limit = options_.min_offset + drift_budget_;
  const double yaw_limit = options_.min_offset_deg * M_PI / 180.0 + yaw_budget_;
  if (dxy <= xy_limit && dyaw <= yaw_limit) return true;
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "a correction of %.2f m and %.1f° is more than the odometry can have drifted since the last fix "
                "(%.2f m, %.1f°)",
                dxy, dyaw * 180.0 / M_PI, xy_limit, yaw_limit * 180.0 / M_PI);
  *why = buf;
  return false;
}

std::optional<Pose2> Localizer::realignGlobally(const Scan& scan, const world_model::HybridMap& map, std::string* why) {
  // The whole map's field, built once while the map stays (the robot holds
  // still and maps nothing while it re-aligns).
  if (whole_scans_ != map.scans) {
    whole_.setMap(map.walls);
    whole_scans_ = map.scans;
  }
  // The heading step: a cell at the LiDAR's reach of the matched returns.
  const double yaw_step = map.walls.resolution / std::max(1.0, options_.field_radius);
  const world_model::GlobalScanMatch g = whole_.matchGlobally(scan, yaw_step, options_.realign_global_separation);
  stats_.realign_global_score = g.score;
  stats_.realign_global_runner_up = g.runner_up_score;
  if (!g.ok) {
    *why = g.why;
    return std::nullopt;
  }
  char buf[240];
  if (g.runner_up_score > options_.realign_global_ratio * g.score) {
    std::snprintf(buf, sizeof buf,
                  "two places fit as well: (%.2f, %.2f, %.0f°) scores %.2f and (%.2f, %.2f, %.0f°) %.2f (a symmetric "
                  "building: not guessed)",
                  g.best.x, g.best.y, g.best.yaw * 180.0 / M_PI, g.score, g.runner_up.x, g.runner_up.y,
                  g.runner_up.yaw * 180.0 / M_PI, g.runner_up_score);
    *why = buf;
    return std::nullopt;
  }
  // Refined around the best, as a re-alignment near the journal's pose is.
  wide_.setMap(map.walls, g.best.position(), options_.field_radius + options_.realign_xy);
  field_scans_ = -1;  // the wide matcher's field is this one's now
  const world_model::ScanMatch m = wide_.match(scan, g.best);
  if (!m.ok || !m.constrained_x || !m.constrained_y) {
    std::snprintf(buf, sizeof buf, "its best pose (%.2f, %.2f) does not hold: %s", g.best.x, g.best.y,
                  m.ok ? "not fixed in both directions" : m.why.c_str());
    *why = buf;
    return std::nullopt;
  }
  return m.pose;
}

void Localizer::ensureField(const world_model::HybridMap& map, const Vec2& at) {
  if (field_scans_ == map.scans && (at - field_centre_).norm() < 1.0) return;
  matcher_.setMap(map.walls, at, options_.field_radius);
  field_scans_ = map.scans;
  field_centre_ = at;
}

void Localizer::trackScan(const Scan& scan, const Pose2& odom, const world_model::HybridMap& map) {
  const auto t0 = std::chrono::steady_clock::now();
  const Pose2 guess = correct(odom);
  ensureField(map, guess.position());
  const std::vector<Vec2> returns = matcher_.wallReturns(scan);
  if (ndt_.cells() > 0) {
    // A few hundred returns evenly by bearing are enough to fit.
    std::vector<Vec2> pts;
    const size_t step = std::max<size_t>(1, returns.size() / 360);
    for (size_t k = 0; k < returns.size(); k += step) pts.push_back(returns[k]);
    ++stats_.tracked;
    const double max_yaw = options_.track_max_step_deg * M_PI / 180.0;
    const world_model::NdtFit m = ndt_.fit(pts, guess);
    const double dxy = (m.pose.position() - guess.position()).norm();
    const double dyaw = wrapAngle(m.pose.yaw - guess.yaw);
    const bool within = dxy <= options_.track_max_step && std::abs(dyaw) <= max_yaw;
    if (m.ok && within && m.inliers >= options_.min_inliers) {
      // Part of the way (a scan's fit is noisy; the drift is steady), and
      // in each of the fit's eigen-directions by how sharply it fixes that
      // direction against the odometry's own step (track_prior): a
      // corridor's axis, which a few door frames barely fix, follows the
      // odometry, not the noise of those few returns.
      const double lever = ndt_.options().yaw_lever;
      const Eigen::Vector3d d(m.pose.x - guess.x, m.pose.y - guess.y, lever * dyaw);
      Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(m.information);
      const double prior = 1.0 / (options_.track_prior * options_.track_prior);
      Eigen::Vector3d move = Eigen::Vector3d::Zero();
      for (int k = 0; k < 3; ++k) {
        const double lambda = std::max(0.0, es.eigenvalues()(k));
        const Eigen::Vector3d v = es.eigenvectors().col(k);
        move += v * (v.dot(d) * options_.track_gain * lambda / (lambda + prior));
      }
      const Pose2 to{guess.x + move(0), guess.y + move(1), wrapAngle(guess.yaw + move(2) / lever)};
      correction_ = to.compose(odom.inverse());
      ++stats_.track_applied;
      lost_ = 0;
      pending_jump_.reset();
      fixed();
    } else {
      // The guess does not fit (a relocalising odometry's jump, or a wrong
      // fit): a wide fit. Taken whole when it puts many more of the returns
      // on the walls than the guess does, within the correlative window,
      // and the next scan's agrees with it.
      bool jumped = false;
      if (!m.ok || m.guess_inliers < options_.min_inliers) {
        const world_model::NdtFit w = ndt_.fit(pts, guess, true);
        const double wxy = (w.pose.position() - guess.position()).norm();
        const double wyaw = std::abs(wrapAngle(w.pose.yaw - guess.yaw));
        if (w.ok && w.constrained_x && w.constrained_y && w.inliers >= options_.min_inliers &&
            w.inliers >= w.guess_inliers + 0.2 && wxy <= options_.search_xy &&
            wyaw <= options_.search_yaw_deg * M_PI / 180.0) {
          const Pose2 target = w.pose.compose(odom.inverse());
          std::string over;
          if (!withinBudget(target, &over)) {
            ++stats_.over_budget;
            stats_.last_rejection = "tracking: " + over;
            pending_jump_.reset();
          } else if (pending_jump_ && agree(*pending_jump_, target, options_)) {
            correction_ = target;
            ++stats_.jumps;
            pending_jump_.reset();
            lost_ = 0;
            jumped = true;
            fixed();
          } else {
            pending_jump_ = target;
          }
        } else {
          pending_jump_.reset();
        }
      }
      // New ground: the tracking's map holds almost nothing of what the
      // scan sees, so there is nothing to fit. It goes on from the pose
      // held and maps the scan (below), as the walls layer does.
      const bool new_ground = !jumped && options_.track_new_ground > 0.0 && pts.size() >= 30 &&
                              ndt_.covered(pts, guess, 1.0) < options_.track_new_ground;
      if (new_ground) {
        if (lost_ > 0) ++stats_.new_ground;
        lost_ = 0;
        pending_jump_.reset();
      } else if (!jumped) {
        // Nothing moves, and nothing goes into the map until a fit is
        // accepted or a correlative match confirms the pose (matchScan).
        if (lost_++ == options_.lost_scans) ++stats_.track_lost;
        char buf[64];
        std::snprintf(buf, sizeof buf, "%.0f %% of the returns on the walls", 100.0 * m.inliers);
        stats_.last_rejection = !m.ok     ? "tracking: " + m.why
                                : !within ? std::string("tracking: a fit too far from the odometry's pose")
                                          : std::string("tracking: only ") + buf;
      }
    }
  }
  // The returns that lie on the walls layer's walls (not people, trolleys
  // or furniture), at the pose now held, into the distributions. Not while
  // lost: the pose may be wrong, and what it saw would go in where it is not.
  if (lost_ == 0) {
    const Pose2 at = correct(odom);
    std::vector<Vec2> on_walls;
    on_walls.reserve(returns.size());
    for (const Vec2& q : returns) {
      const Vec2 p = at.transform(q);
      if (matcher_.wallDistance(p) <= options_.ndt_wall_gate) on_walls.push_back(p);
    }
    // A scan mostly off the layer's walls is held at a wrong pose (or sees
    // mostly what is not a wall): none of it goes in.
    if (on_walls.size() >= options_.min_inliers * returns.size()) ndt_.insert(on_walls);
  }
  stats_.track_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
}

void Localizer::matchScan(const Scan& scan, const Pose2& odom, const world_model::HybridMap& map) {
  const auto t0 = std::chrono::steady_clock::now();
  ensureField(map, correct(odom).position());
  ++stats_.matches;
  const world_model::ScanMatch m = matcher_.match(scan, correct(odom));
  stats_.match_ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  if (m.ok) {
    ++stats_.accepted;
    // The correction that would put this scan where it matched.
    const Pose2 target = m.pose.compose(odom.inverse());
    const double dxy = (target.position() - correction_.position()).norm();
    const double dyaw = wrapAngle(target.yaw - correction_.yaw);
    stats_.largest_offset = std::max(stats_.largest_offset, dxy);
    std::string over;
    if ((dxy > options_.min_offset || std::abs(dyaw) > options_.min_offset_deg * M_PI / 180.0) &&
        !withinBudget(target, &over)) {
      ++stats_.over_budget;
      stats_.last_rejection = over;
      pending_.reset();
    } else if (dxy > options_.min_offset || std::abs(dyaw) > options_.min_offset_deg * M_PI / 180.0) {
      // Two matches in a row that agree (within half the dead band): one
      // match alone may be a wrong one (a glass wall, a crowd).
      if (pending_ && agree(*pending_, target, options_)) {
        const Pose2 mean{0.5 * (pending_->x + target.x), 0.5 * (pending_->y + target.y),
                         wrapAngle(pending_->yaw + 0.5 * wrapAngle(target.yaw - pending_->yaw))};
        correction_ = partWay(correction_, mean, options_.gain);
        ++stats_.applied;
        pending_.reset();
        lost_ = 0;  // the pose is held again: the tracking resumes from it
        fixed();
      } else {
        pending_ = target;
      }
    } else {
      pending_.reset();
      // The pose agrees with the walls layer: the tracking may start from
      // it. Only before it has a map of its own: once it has one, the
      // walls layer follows a wrong pose within a second of mapping, and
      // only the tracking's own fit (or a correction above) ends a loss.
      if (ndt_.cells() == 0) lost_ = 0;
    }
  } else {
    stats_.last_rejection = m.why;
    pending_.reset();
  }
}

void Localizer::save(ArchiveWriter& w) const {
  w.section("localizer");
  w.pose(correction_);
  w.i64(scans_);
  for (int v : {stats_.matches, stats_.accepted, stats_.applied, stats_.tracked, stats_.track_applied}) w.i32(v);
  w.f64(stats_.largest_offset);
  w.i32(lost_);
  w.i32(stats_.track_lost);
  w.i32(stats_.jumps);
  ndt_.save(w);
  // Version 4: the drift budget, the dock's sightings, new ground.
  w.f64(drift_budget_);
  w.f64(yaw_budget_);
  w.boolean(has_fix_);
  w.boolean(last_odom_.has_value());
  w.pose(last_odom_.value_or(Pose2{0.0, 0.0, 0.0}));
  w.f64(last_stamp_);
  for (int v : {stats_.over_budget, stats_.dock_sightings, stats_.dock_refused, stats_.new_ground}) w.i32(v);
  w.f64(stats_.dock_largest_offset);
  // Version 7: the dock's jumps.
  w.i32(stats_.dock_jumps);
  w.i32(dock_far_run_);
  for (double v : dock_far_sum_) w.f64(v);
  // Version 9: a re-alignment under way (a kill between an odometry jump
  // and its fix must not resume believing the jump).
  w.i32(realign_left_);
  w.boolean(realign_keeps_prior_);
  w.i32(stats_.realign_scans);
  w.str(stats_.realign);
}

void Localizer::load(ArchiveReader& r) {
  r.section("localizer");
  correction_ = r.pose("odometry correction");
  scans_ = r.range("localizer scans", 0, INT64_MAX);
  for (int* v : {&stats_.matches, &stats_.accepted, &stats_.applied, &stats_.tracked, &stats_.track_applied})
    *v = r.i32("localizer count");
  stats_.largest_offset = r.finite("largest offset");
  lost_ = r.i32("scans the tracking was lost for");
  stats_.track_lost = r.i32("times the tracking was lost");
  stats_.jumps = r.i32("jumps the tracking took");
  if (lost_ < 0 || stats_.track_lost < 0) r.fail("a negative count of lost tracking");
  ndt_.load(r);
  field_scans_ = -1;
  if (r.version() >= 4) {
    drift_budget_ = r.finite("drift budget");
    yaw_budget_ = r.finite("heading drift budget");
    if (drift_budget_ < 0.0 || yaw_budget_ < 0.0) r.fail("a negative drift budget");
    has_fix_ = r.boolean("pose fixed since the start");
    const bool has_odom = r.boolean("last odometry pose known");
    const Pose2 odom = r.pose("last odometry pose");
    last_odom_.reset();
    if (has_odom) last_odom_ = odom;
    last_stamp_ = r.finite("last scan's stamp");
    for (int* v : {&stats_.over_budget, &stats_.dock_sightings, &stats_.dock_refused, &stats_.new_ground}) {
      *v = r.i32("localizer count");
      if (*v < 0) r.fail("a negative localizer count");
    }
    stats_.dock_largest_offset = r.finite("largest dock offset");
  }
  if (r.version() >= 7) {
    stats_.dock_jumps = r.i32("the dock's jumps");
    dock_far_run_ = r.i32("refused dock sightings in a row");
    if (stats_.dock_jumps < 0 || dock_far_run_ < 0) r.fail("a negative count of the dock's sightings");
    for (double& v : dock_far_sum_) v = r.finite("the far sightings' sum");
  }
  realign_left_ = 0;
  realign_keeps_prior_ = false;
  if (r.version() >= 9) {
    realign_left_ = r.i32("re-alignment's scans left");
    realign_keeps_prior_ = r.boolean("re-alignment keeps its prior");
    stats_.realign_scans = r.i32("re-alignment's scans");
    if (realign_left_ < 0 || stats_.realign_scans < 0) r.fail("a negative count of re-alignment scans");
    stats_.realign = r.str("re-alignment's outcome");
  }
}

}  // namespace trolleybot::nodes
