#include "nodes/executive.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "common/errors.h"

namespace trolleybot::nodes {

namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

/// A scan taken in and not yet mapped: its preparation (HybridMapper::prepare,
/// a pure function of the scan and the load state) on the workers, one unit
/// of work at 1 / latency_periods units a period — so it is due exactly
/// latency_periods after it arrived — or done at once without prepare_thread.
struct Executive::PendingScan {
  Workers::Ticket<world_model::PreparedScan> ticket;
  std::optional<world_model::PreparedScan> ready;
  long due = 0;
};

const OptionTable<ExecutiveOptions>& executiveOptionTable() {
  using O = ExecutiveOptions;
  static const auto t =
      OptionTable<O>()
          .number("tick_rate", &O::tick_rate, 0.1, 1000.0, "Hz", "BT ticks per second of the robot's clock")
          .number("max_sim_time", &O::max_sim_time, 1.0, 1e7, "s", "the mission ends (timeout) here")
          .number("progress_period", &O::progress_period, 0.0, 1e6, "s", "between progress lines (0: none)");
  return t;
}

Executive::~Executive() {
  // Nothing in flight may outlive what it reads.
  ctx_.navigator.setWorkers(nullptr);
  ctx_.mapper.setWorkers(nullptr);
  ctx_.workers = nullptr;
}

Executive::Executive(MissionContext& context, bt::Tree& tree, const ExecutiveOptions& options)
    : ctx_(context),
      tree_(&tree),
      options_(options),
      workers_(context.skills.workers.threads, options.timing),
      guard_(context) {
  ctx_.sink = options_.sink;
  std::string why;
  if (!executiveOptionTable().check(options_, &why)) throw InputError("executive", why);
  subscribe(tree);
  if (options_.home_tree) subscribe(*options_.home_tree);
  ctx_.navigator.setWorkers(&workers_);
  ctx_.mapper.setWorkers(&workers_);
  ctx_.workers = &workers_;
  // A journal resumed in the middle of a re-alignment after a jump: its end is logged as if never stopped.
  jump_realigning_ = ctx_.localizer.realigning() && ctx_.localizer.realignKeepsPrior();
}

void Executive::subscribe(bt::Tree& tree) {
  tree.subscribe([this](double, const bt::TreeNode& node, bt::NodeStatus prev, bt::NodeStatus next) {
    if (next == bt::NodeStatus::RUNNING && node.type() == bt::NodeType::ACTION) ctx_.active_node = node.fullPath();
    // Leaves only: a control node that halts itself on finishing passes through IDLE.
    if (node.type() != bt::NodeType::ACTION && node.type() != bt::NodeType::CONDITION) return;
    NodeCounts& n = node_counts_[node.registrationID()];
    if (prev == bt::NodeStatus::IDLE && next != bt::NodeStatus::IDLE && next != bt::NodeStatus::SKIPPED) ++n.started;
    if (next == bt::NodeStatus::SUCCESS) ++n.succeeded;
    if (next == bt::NodeStatus::FAILURE) ++n.failed;
    if (prev == bt::NodeStatus::RUNNING && next == bt::NodeStatus::IDLE) ++n.halted;
  });
}

int Executive::mapScans(MissionTimes* times) {
  const world_model::MapperOptions& mo = ctx_.mapper.options().mapper;
  int mapped = 0;
  if (mo.latency_periods <= 0) {
    while (std::optional<Scan> scan = ctx_.robot.pollScan()) {
      if (repeatedFrame(*scan)) continue;
      if (!ctx_.localizer.observe(&*scan, ctx_.mapper.map())) continue;  // its pose not known yet: not mapped
      const auto t = std::chrono::steady_clock::now();
      ctx_.mapper.update(*scan, ctx_.holding());
      times->mapping.push_back(msSince(t));
      ++mapped;
      guard_.takeScan(*scan);
    }
    return mapped;
  }
  // Due scans first (they arrived latency_periods ago), in order.
  while (!pending_scans_.empty() && pending_scans_.front()->due <= period_index_) {
    PendingScan& p = *pending_scans_.front();
    if (!p.ready) {
      // Simulated: one unit is due at latency_periods, exactly. Wall clock:
      // not there yet, mapped (with the scans after it) when it is.
      if (!p.ticket.due()) break;
      p.ready = p.ticket.take();
    }
    world_model::PreparedScan prepared = std::move(*p.ready);
    pending_scans_.erase(pending_scans_.begin());
    // A scan taken before a grasp or a release saw the load where it was
    // then: it would put the trolley in the gripper back into the map (or
    // leave a released one out), so it is not mapped.
    if (prepared.holding != ctx_.holding()) continue;
    ctx_.mapper.integrate(std::move(prepared));
    times->mapping.push_back(ctx_.mapper.lastTimes().total_ms);  // prepare (on whichever thread) + integrate
    ++mapped;
  }
  // New scans: the safety guard reads them at once; the map later.
  while (std::optional<Scan> scan = ctx_.robot.pollScan()) {
    if (repeatedFrame(*scan)) continue;
    // Into the map frame (matched against the drift); a scan whose pose is
    // not known yet (re-aligning) is not mapped.
    if (!ctx_.localizer.observe(&*scan, ctx_.mapper.map())) continue;
    guard_.takeScan(*scan);
    auto p = std::make_unique<PendingScan>();
    p->due = period_index_ + mo.latency_periods;
    const bool holding = ctx_.holding();
    if (mo.prepare_thread) {
      const world_model::HybridMapper& mapper = ctx_.mapper;  // prepare() reads nothing integrate() changes
      p->ticket = workers_.submit<world_model::PreparedScan>(
          1.0 / mo.latency_periods, [&mapper, scan = *scan, holding](WorkMeter& m) {
            world_model::PreparedScan r = mapper.prepare(scan, holding);
            m.add(1);
            return r;
          });
    } else {
      p->ready = ctx_.mapper.prepare(*scan, holding);
    }
    pending_scans_.push_back(std::move(p));
  }
  return mapped;
}

void Executive::observeTrolleys() {
  std::vector<Pose2> seen;
  if (!ctx_.holding())  // a held trolley blocks the camera: its silence means nothing
    for (const hw::TrolleyDetection& d : ctx_.robot.detections()) seen.push_back(ctx_.localizer.correct(d.pose));
  const skills::TrolleyRegistry::Observation obs = ctx_.trolleys.observe(seen, ctx_.now, ctx_.mapper.map().proposals);
  for (const auto& [trolley, proposal] : obs.confirmed) {
    ctx_.mapper.judgeProposal(proposal, world_model::ProposalState::kTrolley);
    ctx_.log("proposal " + std::to_string(proposal) + " confirmed: trolley " + std::to_string(trolley));
  }
  for (int id : obs.created)
    if (const skills::KnownTrolley* k = ctx_.trolleys.find(id); k && k->proposal < 0)
      ctx_.log("trolley " + std::to_string(id) + " seen by the camera");
  if (!ctx_.holding()) noticeGone(obs.in_view);
  ctx_.trolleys_in_view.clear();
  for (int id : obs.in_view)  // a trolley put off until later does not interrupt the mission
    if (ctx_.trolleys.find(id) && !ctx_.memory.trolleyPutOff(id, ctx_.now)) ctx_.trolleys_in_view.push_back(id);
}

bool Executive::sense(MissionResult* res) {
  hw::Robot& robot = ctx_.robot;
  ctx_.now = robot.clock().now();
  if (ctx_.now > last_now_ + 1e-9) period_ = ctx_.now - last_now_;  // the safety check's look-ahead
  last_now_ = ctx_.now;
  noticeOdometryJump(robot.pose());
  // The dock's marker fixes the pose near the dock, where a release must
  // be within the dock's radius (the odometry's drift does not reach it).
  if (ctx_.localizer.usesDockMarker())
    if (const std::optional<hw::DockSighting> d = robot.dockSighting()) {
      const Pose2 before = ctx_.localizer.correct(robot.pose());
      const int jumps = ctx_.localizer.stats().dock_jumps;
      if (ctx_.localizer.sightDock(d->dock_in_base, ctx_.inputs.dock, robot.pose())) {
        if (ctx_.localizer.stats().dock_jumps > jumps) {
          char buf[200];
          std::snprintf(buf, sizeof buf,
                        "the dock's marker, %d sightings in a row, puts the robot %.2f m from the pose held: the pose "
                        "jumps there",
                        ctx_.localizer.options().dock_jump_after,
                        (ctx_.localizer.correct(robot.pose()).position() - before.position()).norm());
          ctx_.log(buf);
        } else if (ctx_.now - last_dock_sighting_ > 30.0) {
          const Pose2 base = ctx_.inputs.dock.compose(d->dock_in_base.inverse());
          char buf[160];
          std::snprintf(buf, sizeof buf, "the dock's marker seen %.1f m away: the pose was %.2f m off", d->range,
                        (base.position() - before.position()).norm());
          ctx_.log(buf);
        }
        last_dock_sighting_ = ctx_.now;
      }
    }
  ctx_.state = {ctx_.localizer.correct(robot.pose()), robot.speed(), robot.steeringAngle()};
  ctx_.motion.add(ctx_.now, ctx_.state.pose.position());  // IsStuck reads it
  res->distance += (ctx_.state.pose.position() - last_position_).norm();
  last_position_ = ctx_.state.pose.position();
  if (ctx_.now - t0_ >= options_.max_sim_time) {
    res->outcome = "timeout";
    res->reason =
        "the mission's time limit of " + std::to_string(static_cast<long>(options_.max_sim_time)) + " s ran out";
    ctx_.log(res->reason);
    return false;
  }
  if (options_.stop_requested && options_.stop_requested()) {
    res->outcome = "aborted";
    res->reason = "stopped on request (a signal or the operator)";
    ctx_.log(res->reason);
    return false;
  }
  noticeSlip();
  res->scans += mapScans(&res->times);
  if (!ctx_.localizer.realignFailure().empty()) {
    res->outcome = "gave_up";
    res->reason = ctx_.localizer.realignFailure() + "; the robot did not move";
    ctx_.log(res->reason);
    return false;
  }
  observeTrolleys();
  return true;
}

void Executive::noticeSlip() {
  hw::Robot& robot = ctx_.robot;
  if (!ctx_.holding() || robot.holdingTrolley() || robot.pollGripper().state == hw::GripperStatus::State::kRunning) {
    empty_periods_ = 0;
    return;
  }
  // Empty for a few periods in a row: a gripper state that arrives late
  // (a robot's gripper topic) is not taken for a slip.
  if (++empty_periods_ < kSlipPeriods) return;
  empty_periods_ = 0;
  // The gripper is empty with no gripper action under way: the trolley
  // slipped out. It lies about where the gripper held it (the camera and the
  // LiDAR will say where exactly); a seen trolley again.
  const skills::KnownTrolley* held = ctx_.trolleys.find(ctx_.held_trolley);
  if (!held || held->state != skills::KnownTrolley::State::kHeld) return;  // not a grasp of ours
  skills::KnownTrolley* k = ctx_.putDownHeld();
  const Vec2 centre = k->pose.position();
  ctx_.trolleys.setState(k->id, skills::KnownTrolley::State::kSeen, ctx_.now);
  ++k->slips;
  k->slipped = true;
  k->sightings = 0;  // where it rolled to: the next detections say, not the mean of those before
  char buf[160];
  std::snprintf(buf, sizeof buf, "trolley %d slipped out of the gripper at (%.2f, %.2f) (slip %d): seen again", k->id,
                centre.x(), centre.y(), k->slips);
  ctx_.log(buf);
}

Executive::LidarView Executive::lidarAt(const Pose2& trolley, const Vec2& eye, const Vec2& near_side) const {
  LidarView v;
  const skills::ManipulationOptions& m = ctx_.skills.manipulation;
  const Polygon2 where = ctx_.trolleyFootprint(trolley, m.gone_margin);
  const OccupancyGrid2D& walls = ctx_.mapper.map().walls;
  const Vec2 line = near_side - eye;
  const double length = line.norm();
  for (const Vec2& p : guard_.viewPoints()) {  // not points(): those end 3 m out, short of the camera's 5 m
    if (pointInPolygon(where, p)) {
      v.inside += walls.at(p) != Cell::kOccupied;  // a wall beside the trolley is no trolley
      continue;
    }
    // Within 0.25 m of the camera's line to the trolley's near side, past the body.
    const double along = length > 1e-9 ? (p - eye).dot(line) / length : 0.0;
    if (along < 0.5 || along > length) continue;
    v.in_front += (p - eye - line * (along / length)).norm() < 0.25;
  }
  return v;
}

void Executive::noticeGone(const std::vector<int>& detected) {
  const skills::ManipulationOptions& m = ctx_.skills.manipulation;
  if (m.gone_after <= 0) return;
  const CameraModel& cam = ctx_.model.camera;
  const Pose2& pose = ctx_.state.pose;
  const Vec2 eye = pose.transform({ctx_.model.gripper.offset, 0.0});
  const double half_fov = cam.horizontal_fov / 2 - 5.0 * M_PI / 180.0;
  const double range = std::min(m.gone_range, cam.range);
  const world_model::HybridMap& map = ctx_.mapper.map();
  for (const skills::KnownTrolley& seen : ctx_.trolleys.trolleys()) {
    if (seen.state != skills::KnownTrolley::State::kSeen) continue;
    const Vec2 rel = seen.pose.position() - eye;
    if (std::find(detected.begin(), detected.end(), seen.id) != detected.end()) {  // there (missed reset)
      // Seen near: from here the LiDAR's returns are dense enough to miss nothing there.
      if (m.gone_returns > 0 && !seen.lidar_looked && rel.norm() <= range)
        ctx_.trolleys.find(seen.id)->lidar_looked = true;
      // Seen by the camera: does the LiDAR see something there too?
      if (m.gone_returns > 0 && !seen.lidar_seen && rel.norm() <= cam.range &&
          lidarAt(seen.pose, eye, eye).inside >= m.gone_returns)
        ctx_.trolleys.find(seen.id)->lidar_seen = true;
      // Seen near: did it stand there when the robot first saw that floor?
      if (seen.arrival == skills::KnownTrolley::Arrival::kUnknown && rel.norm() <= cam.range) judgeArrival(seen.id);
      continue;
    }
    const double dist = rel.norm();
    if (dist < 1.0 || dist > range) continue;
    if (std::abs(wrapAngle(std::atan2(rel.y(), rel.x()) - pose.yaw)) > half_fov) continue;
    // Nothing the map knows between the camera and the trolley's near side.
    const Vec2 near_side = eye + rel * ((dist - 0.6) / dist);
    if (!lineOfSight(map.band, eye, near_side)) continue;
    skills::KnownTrolley* k = ctx_.trolleys.find(seen.id);
    if (m.gone_returns > 0) {
      // The LiDAR's say: something still stands where the trolley stood (a
      // trolley the camera missed), or in front of it (a person): no miss.
      const LidarView v = lidarAt(seen.pose, eye, near_side);
      if (v.inside >= m.gone_returns) {
        k->missed = 0;
        continue;
      }
      if (v.in_front > 0) continue;
    }
    if (++k->missed < m.gone_after) continue;
    // The camera saw it and no longer does. If the LiDAR never saw anything
    // there either, it is more likely a false detection than a trolley
    // someone moved: gone all the same (no target), but not searched for
    // (SelectSearchViewpoint counts lidar_seen trolleys only).
    const bool phantom = !ctx_.trolleys.corroborated(*k);
    char buf[240];
    std::snprintf(buf, sizeof buf,
                  "not at (%.2f, %.2f) where it was seen: in clear view %.1f m away for %d camera frames and not "
                  "detected%s",
                  k->pose.x, k->pose.y, dist, k->missed,
                  phantom ? ", and the LiDAR never saw anything there (a false detection?)" : " (moved?)");
    ctx_.trolleys.setState(k->id, skills::KnownTrolley::State::kGone, ctx_.now, buf);
    ctx_.log("trolley " + std::to_string(k->id) + " gone: " + buf);
  }
}

void Executive::judgeArrival(int id) {
  // Office seed 8 with every fault (stop 52), occupied / appeared cells of
  // the footprint: two trolleys that stood there all along 14 / 2 and
  // 44 / 16 when first judged (the LiDAR sees floor through their frames
  // now and then before it hits them), two that someone had moved there
  // 18 / 18 and 41 / 37. A handful of cells says nothing yet.
  constexpr int kMinCells = 8;
  constexpr double kPutFraction = 0.7;
  constexpr double kAfter = 5.0;  // [s] seen bare this long before hit: not the same sweep
  skills::KnownTrolley* k = ctx_.trolleys.find(id);
  if (!k) return;
  const world_model::HybridMapper::Appearance a = ctx_.mapper.appearedIn(ctx_.trolleyFootprint(k->pose, 0.0), kAfter);
  if (a.occupied < kMinCells) return;
  const bool put = a.appeared >= kPutFraction * a.occupied;
  k->arrival = put ? skills::KnownTrolley::Arrival::kPut : skills::KnownTrolley::Arrival::kStood;
  if (!put) return;
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "trolley %d stands on floor the LiDAR had seen bare: %d of the %d cells it occupies were seen free "
                "before (someone put it there)",
                id, a.appeared, a.occupied);
  ctx_.log(buf);
}

void Executive::noticeOdometryJump(const Pose2& odom) {
  if (jump_realigning_ && !ctx_.localizer.realigning()) {  // how the re-alignment after a jump ended
    jump_realigning_ = false;
    const Localizer::Stats& st = ctx_.localizer.stats();
    char buf[200];
    if (st.realign == "done")
      std::snprintf(buf, sizeof buf,
                    "re-aligned after the odometry's jump in %d scans, %.2f m and %.1f° from the pose before",
                    st.realign_scans, st.realign_offset, st.realign_offset_deg);
    else
      std::snprintf(buf, sizeof buf,
                    "no scan fixed the pose after the odometry's jump (%d scans): the pose before it is kept (%s)",
                    st.realign_scans, st.last_rejection.c_str());
    ctx_.log(buf);
  }
  if (!odom.isFinite()) return;  // the robot's own check refuses it; no step to measure
  const std::optional<Pose2> before = last_odom_;
  last_odom_ = odom;
  const world_model::LocalizationOptions& o = ctx_.localizer.options();
  if (!before || ctx_.localizer.realigning() || !(o.realign_jump > 0.0)) return;
  // What the base can do in a period: its top speed, and its tightest turn at it.
  const RobotBase& b = ctx_.model.base;
  const double step = (odom.position() - before->position()).norm();
  const double turn = std::abs(wrapAngle(odom.yaw - before->yaw));
  const double reach = b.max_speed * period_;
  const double reach_turn = reach * std::tan(b.max_steer) / b.wheelbase;
  if (step <= o.realign_jump + reach && turn <= o.realign_jump_deg * M_PI / 180.0 + reach_turn) return;
  // The base moved at most `reach` since the period before: the mission's
  // pose then is the prior, well within the re-alignment's window.
  const Pose2 prior = ctx_.state.pose;
  ctx_.localizer.beginRealignment(prior, odom, /*keep_prior=*/true);
  jump_realigning_ = true;
  char buf[240];
  std::snprintf(buf, sizeof buf,
                "the odometry jumped %.2f m and %.1f° in one control period (a relocalisation?): the robot holds while "
                "the scans are re-aligned with the map around (%.2f, %.2f)",
                step, turn * 180.0 / M_PI, prior.x, prior.y);
  ctx_.log(buf);
}

bool Executive::repeatedFrame(const Scan& scan) {
  // FNV-1a over the ranges: the noise of a real return makes two frames
  // alike point for point only when a driver sent the same one twice.
  uint64_t h = 1469598103934665603ULL;
  for (float r : scan.range) {
    uint32_t bits = 0;
    std::memcpy(&bits, &r, sizeof bits);
    h = (h ^ bits) * 1099511628211ULL;
  }
  // The same points at another pose would paint old returns in new places;
  // at the same pose (a robot standing still without range noise) they are
  // the truth again, and used.
  const Pose2& at = scan.sensor_pose;
  const bool moved = (at.position() - last_frame_pose_.position()).norm() > 0.01 ||
                     std::abs(wrapAngle(at.yaw - last_frame_pose_.yaw)) > 0.005;
  const bool same = h == last_frame_hash_ && scan.range.size() == last_frame_size_ && !scan.range.empty() && moved;
  last_frame_hash_ = h;
  last_frame_size_ = scan.range.size();
  if (!same) last_frame_pose_ = at;
  if (!same) {
    repeating_ = false;
    return false;
  }
  ++frames_repeated_;
  if (!repeating_) ctx_.log("a LiDAR frame repeats the one before point for point: not used (a frozen driver)");
  repeating_ = true;
  return true;
}

bool Executive::holdIfAsked(MissionResult* res) {
  // Until the restarted odometry is re-aligned with the map, the robot stays where it is.
  const std::string why = ctx_.localizer.realigning()
                              ? std::string("re-aligning the restarted odometry with the saved map")
                          : options_.hold ? options_.hold()
                                          : std::string();
  if (!why.empty()) {
    if (hold_.empty()) {
      ++res->holds;
      hold_since_ = ctx_.now;
      ctx_.log("holding: " + why);
      if (status_ == bt::NodeStatus::RUNNING) tree_->haltTree();
      status_ = bt::NodeStatus::IDLE;
      if (ctx_.navigator.active()) ctx_.navigator.cancel();
    }
    hold_ = why;
    return false;
  }
  if (!hold_.empty()) {
    ctx_.log("resumed after holding " + std::to_string(static_cast<long>(std::lround(ctx_.now - hold_since_))) +
             " s (" + hold_ + ")");
    res->held_s += ctx_.now - hold_since_;
    hold_.clear();
    ctx_.motion = MotionHistory();  // a pause is not being stuck
    next_tick_ = ctx_.now;
  }
  if (!going_home_ && options_.home_tree && options_.return_home && options_.return_home()) {
    going_home_ = true;
    ctx_.log("return home requested: the mission's tree is halted, the home tree runs");
    if (status_ == bt::NodeStatus::RUNNING) tree_->haltTree();
    status_ = bt::NodeStatus::IDLE;
    if (ctx_.navigator.active()) ctx_.navigator.cancel();
    tree_ = options_.home_tree;
    next_tick_ = ctx_.now;
  }
  return true;
}

bool Executive::decide(MissionResult* res) {
  if (!holdIfAsked(res)) return true;
  // With a mapping latency the first scan is mapped a period late: the tree
  // waits for it, the nodes plan on the map.
  const bool first_mapped = ctx_.mapper.options().mapper.latency_periods <= 0 || ctx_.mapper.map().scans > 0;
  if (ctx_.now + 1e-9 < next_tick_ || !first_mapped) return true;
  next_tick_ += 1.0 / options_.tick_rate;
  const auto t = std::chrono::steady_clock::now();
  try {
    status_ = tree_->tickOnce();
  } catch (const std::exception& e) {  // the tree has halted itself
    status_ = bt::NodeStatus::IDLE;
    res->outcome = "error";
    res->reason = e.what();
    ctx_.log(std::string("error: ") + e.what());
    return false;
  }
  res->times.tick.push_back(msSince(t));
  ++res->ticks;
  if (status_ == bt::NodeStatus::SUCCESS && going_home_) {
    res->outcome = "returned_home";
    res->reason = "the operator asked the robot home; the home tree succeeded";
    return false;
  }
  if (status_ == bt::NodeStatus::SUCCESS) {
    // Exploration is finished when no open frontier is left; what else the
    // tree leaves (proposals, trolleys) is its own choice (explore_only).
    const bool finished = ctx_.openFrontiers() == 0 && !ctx_.holding();
    res->outcome = finished ? "complete" : "incomplete";
    if (!finished) {
      char buf[200];
      std::snprintf(buf, sizeof buf,
                    "the tree succeeded with exploration unfinished: %d open frontiers (%d pending proposals, "
                    "%d trolleys left%s)",
                    ctx_.openFrontiers(), ctx_.pendingProposals(), ctx_.trolleysLeft(),
                    ctx_.holding() ? ", one held" : "");
      res->reason = buf;
    }
    return false;
  }
  if (status_ == bt::NodeStatus::FAILURE) {
    res->outcome = "gave_up";
    res->reason =
        "the tree failed" + (ctx_.events.empty() ? std::string() : "; last event: " + ctx_.events.back().what);
    return false;
  }
  return true;
}

skills::ControlCommand Executive::act() {
  skills::ControlCommand cmd;
  if (ctx_.navigator.active()) ctx_.navigator.step(ctx_.mapper.map(), ctx_.state, ctx_.now, &cmd);
  if (!hold_.empty()) cmd = {};  // holding: stop, whatever is left of a navigation
  cmd = guard_.filter(cmd, period_);
  ctx_.robot.command({cmd.speed, cmd.steer});
  return cmd;
}

void Executive::report(const skills::ControlCommand& cmd,
                       const std::function<void(const MissionContext&)>& after_period,
                       const std::function<std::string()>& progress) {
  if (ctx_.tracing() && (trace_count_++ % 20) == 0) {
    char line[320];
    std::snprintf(line, sizeof line,
                  "state t=%.2f pose (%.2f, %.2f, %.2f) v %.2f steer %.2f nav %s cmd (%.2f, %.2f) node %s path %zu",
                  ctx_.now, ctx_.state.pose.x, ctx_.state.pose.y, ctx_.state.pose.yaw, ctx_.state.speed,
                  ctx_.state.steer, skills::toString(ctx_.navigator.status()), cmd.speed, cmd.steer,
                  ctx_.active_node.c_str(), ctx_.navigator.path().size());
    ctx_.trace(line);
  }
  if (after_period) after_period(ctx_);
  if (options_.progress_period > 0.0 && ctx_.now >= next_progress_ && options_.sink) {
    next_progress_ += options_.progress_period;
    int seen_n = 0, collected = 0;
    for (const auto& k : ctx_.trolleys.trolleys()) {
      ++seen_n;
      collected += k.state == skills::KnownTrolley::State::kCollected;
    }
    char line[400];
    std::snprintf(line, sizeof line, "t = %6.0f s  %s  trolleys seen %d collected %d  frontiers %d  proposals %d  [%s]",
                  ctx_.now - t0_, progress ? progress().c_str() : "", seen_n, collected, ctx_.openFrontiers(),
                  ctx_.pendingProposals(), ctx_.active_node.c_str());
    options_.sink->progress(line);
  }
}

MissionResult Executive::run(const std::function<void(const MissionContext&)>& after_period,
                             const std::function<std::string()>& progress) {
  MissionResult res;
  const auto wall0 = std::chrono::steady_clock::now();
  hw::Robot& robot = ctx_.robot;
  last_now_ = next_tick_ = robot.clock().now();
  t0_ = std::isfinite(options_.mission_start) ? options_.mission_start : last_now_;
  next_progress_ = last_now_ + options_.progress_period;
  last_position_ = ctx_.localizer.correct(robot.pose()).position();
  ctx_.start_time = t0_;
  try {
    for (;;) {
      workers_.setPeriod(period_index_);
      const auto t_period = std::chrono::steady_clock::now();
      const double waited0 = workers_.waitedMs();
      if (!sense(&res)) break;
      if (!decide(&res)) break;
      const auto tc = std::chrono::steady_clock::now();
      const skills::ControlCommand cmd = act();
      res.times.control.push_back(msSince(tc));
      res.times.period.push_back(msSince(t_period) - (workers_.waitedMs() - waited0));
      const auto ts = std::chrono::steady_clock::now();
      robot.step();
      res.times.robot_step.push_back(msSince(ts));
      ++period_index_;
      report(cmd, after_period, progress);
      if (options_.checkpoint) options_.checkpoint([&] { return tally(res); });
    }
  } catch (const std::exception& e) {
    // Outside the tree (the navigator's step, the mapper, a worker's job):
    // the same ending as a node's error, with its report.
    res.outcome = "error";
    res.reason = e.what();
    ctx_.log(std::string("error: ") + e.what());
  }
  if (status_ == bt::NodeStatus::RUNNING) tree_->haltTree();
  if (!hold_.empty()) res.held_s += robot.clock().now() - hold_since_;
  robot.command({0.0, 0.0});
  res.sim_time = robot.clock().now() - t0_;
  res.times.wait_ms = workers_.waitedMs();
  res.jobs = workers_.submitted();
  res.stale_results = ctx_.navigator.staleResults();
  res.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  // The counts of the whole mission (a resumed one's: with the run before).
  const MissionTally t = tally(res);
  res.distance = t.distance;
  res.scans = t.scans;
  res.ticks = t.ticks;
  res.safety_stops = t.safety_stops;
  res.safety_stop_episodes = t.safety_stop_episodes;
  res.blind_stops = t.blind_stops;
  res.frames_repeated = t.frames_repeated;
  res.holds = t.holds;
  res.held_s = t.held_s;
  res.node_counts = t.node_counts;
  return res;
}

MissionTally Executive::tally(const MissionResult& res) const {
  MissionTally t = options_.carried;
  t.distance += res.distance;
  t.scans += res.scans;
  t.ticks += res.ticks;
  t.safety_stops += guard_.stops();
  t.safety_stop_episodes += guard_.episodes();
  t.blind_stops += guard_.blindStops();
  t.frames_repeated += frames_repeated_;
  t.holds += res.holds;
  t.held_s += res.held_s;
  for (const auto& [id, n] : node_counts_) {
    NodeCounts& m = t.node_counts[id];
    m.started += n.started;
    m.succeeded += n.succeeded;
    m.failed += n.failed;
    m.halted += n.halted;
  }
  return t;
}

}  // namespace trolleybot::nodes
