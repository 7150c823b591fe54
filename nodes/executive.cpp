#include "nodes/executive.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <future>
#include <mutex>
#include <thread>

#include "common/errors.h"
#include "nodes/safety_check.h"
#include "world_model/cloud_segmenter.h"

namespace trolleybot::nodes {

namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace

/// Scans taken in and not yet mapped, oldest first, and the worker thread
/// that prepares them (HybridMapper::prepare) when prepare_thread is on.
/// A scan is mapped latency_periods control periods after it arrived,
/// waiting for its preparation if the thread has not finished it: when it
/// is mapped never depends on how long anything took.
struct Executive::Pipeline {
  struct Pending {
    long due = 0;  ///< the control period it is mapped in
    std::future<world_model::PreparedScan> prepared;
  };
  explicit Pipeline(const world_model::HybridMapper& m, bool threaded) : mapper(m) {
    if (threaded) worker = std::thread([this] { loop(); });
  }
  ~Pipeline() {
    {
      std::lock_guard<std::mutex> lock(mutex);
      stop = true;
    }
    wake.notify_all();
    if (worker.joinable()) worker.join();
  }
  std::future<world_model::PreparedScan> submit(Scan scan, bool holding) {
    std::packaged_task<world_model::PreparedScan()> task(
        [this, scan = std::move(scan), holding] { return mapper.prepare(scan, holding); });
    std::future<world_model::PreparedScan> f = task.get_future();
    if (!worker.joinable()) {
      task();  // on this thread, now
      return f;
    }
    {
      std::lock_guard<std::mutex> lock(mutex);
      jobs.push_back(std::move(task));
    }
    wake.notify_one();
    return f;
  }
  void loop() {
    for (;;) {
      std::packaged_task<world_model::PreparedScan()> job;
      {
        std::unique_lock<std::mutex> lock(mutex);
        wake.wait(lock, [this] { return stop || !jobs.empty(); });
        if (stop && jobs.empty()) return;
        job = std::move(jobs.front());
        jobs.pop_front();
      }
      job();
    }
  }

  const world_model::HybridMapper& mapper;  // prepare() is const and reads nothing integrate() changes
  std::deque<Pending> pending;
  std::deque<std::packaged_task<world_model::PreparedScan()>> jobs;
  std::mutex mutex;
  std::condition_variable wake;
  bool stop = false;
  std::thread worker;
};

Executive::~Executive() = default;

Executive::Executive(MissionContext& context, bt::Tree& tree, const ExecutiveOptions& options)
    : ctx_(context), tree_(tree), options_(options), stops_(ctx_.skills.mission.safety_stop_patience) {
  ctx_.sink = options_.sink;
  if (!(options_.tick_rate > 0.0) || !(options_.max_sim_time > 0.0))
    throw InputError("executive", "tick_rate and max_sim_time must be positive");
  tree_.subscribe([this](double, const bt::TreeNode& node, bt::NodeStatus prev, bt::NodeStatus next) {
    if (next == bt::NodeStatus::RUNNING && node.type() == bt::NodeType::ACTION) ctx_.active_node = node.fullPath();
    // Leaves only: a control node that halts itself on finishing passes through IDLE.
    if (node.type() != bt::NodeType::ACTION && node.type() != bt::NodeType::CONDITION) return;
    NodeCounts& n = node_counts_[node.registrationID()];
    if (prev == bt::NodeStatus::IDLE && next != bt::NodeStatus::IDLE && next != bt::NodeStatus::SKIPPED) ++n.started;
    if (next == bt::NodeStatus::SUCCESS) ++n.succeeded;
    if (next == bt::NodeStatus::FAILURE) ++n.failed;
    if (prev == bt::NodeStatus::RUNNING && next == bt::NodeStatus::IDLE) ++n.halted;
  });
  const world_model::MapperOptions& mo = ctx_.mapper.options().mapper;
  if (mo.latency_periods > 0) pipeline_ = std::make_unique<Pipeline>(ctx_.mapper, mo.prepare_thread);
}

int Executive::mapScans(hw::Robot& robot, MissionTimes* times) {
  int mapped = 0;
  if (!pipeline_) {
    while (std::optional<Scan> scan = robot.pollScan()) {
      const auto t = std::chrono::steady_clock::now();
      ctx_.mapper.update(*scan, ctx_.holding());
      prepareSafetyPoints(*scan);
      times->mapping.push_back(msSince(t));
      ++mapped;
      safety_scan_ = std::move(*scan);
    }
    return mapped;
  }
  // Due scans first (they arrived latency_periods ago), in order.
  while (!pipeline_->pending.empty() && pipeline_->pending.front().due <= period_index_) {
    world_model::PreparedScan p = pipeline_->pending.front().prepared.get();
    pipeline_->pending.pop_front();
    // A scan taken before a grasp or a release saw the load where it was
    // then: it would put the trolley in the gripper back into the map (or
    // leave a released one out), so it is not mapped.
    if (p.holding != ctx_.holding()) continue;
    ctx_.mapper.integrate(std::move(p));
    times->mapping.push_back(ctx_.mapper.lastTimes().total_ms);  // prepare (on whichever thread) + integrate
    ++mapped;
  }
  // New scans: the safety check reads them at once; the map later.
  const long due = period_index_ + ctx_.mapper.options().mapper.latency_periods;
  while (std::optional<Scan> scan = robot.pollScan()) {
    prepareSafetyPoints(*scan);
    pipeline_->pending.push_back({due, pipeline_->submit(*scan, ctx_.holding())});
    safety_scan_ = std::move(*scan);
  }
  return mapped;
}

void Executive::prepareSafetyPoints(const Scan& raw) {
  safety_holding_ = ctx_.holding();
  Scan scan = raw;
  const world_model::MapperOptions& mo = ctx_.mapper.options().mapper;
  world_model::maskSelf(&scan, ctx_.model, ctx_.holding(), mo.self_mask_margin, mo.body_mask_margin);
  safety_points_.clear();
  const world_model::ScanToMap to_map(scan);
  const double top = ctx_.model.base.body_height;
  for (size_t i = 0; i < scan.points.size(); ++i) {
    if (!(scan.range[i] > 0.0f) || scan.range[i] > 3.0f) continue;
    const Eigen::Vector3d m = to_map(scan.points[i]);
    if (m.z() < 0.08 || m.z() > top) continue;  // the floor; above the body
    safety_points_.push_back(m.head<2>());
  }
}

bool Executive::unsafe(const skills::ControlCommand& cmd) const {
  SafetyCheckInput in;
  in.pose = ctx_.state.pose;
  in.period = period_;
  in.margin = ctx_.skills.mission.safety_margin;
  in.points = &safety_points_;
  in.ignore = &ctx_.safety_ignore;
  return commandUnsafe(ctx_.model.base, skills::vehicleGeometryOf(ctx_.model, ctx_.holding()), in, cmd);
}

MissionResult Executive::run(const std::function<void(const MissionContext&)>& after_period,
                             const std::function<std::string()>& progress) {
  MissionResult res;
  const auto wall0 = std::chrono::steady_clock::now();
  hw::Robot& robot = ctx_.robot;
  const double t0 = robot.clock().now();
  double next_tick = t0, next_progress = t0 + options_.progress_period;
  Vec2 last_position = robot.pose().position();
  bt::NodeStatus status = bt::NodeStatus::IDLE;
  double last_now = t0;
  ctx_.start_time = t0;
  try {
    for (;;) {
      ctx_.now = robot.clock().now();
      if (ctx_.now > last_now + 1e-9) period_ = ctx_.now - last_now;  // the safety check's look-ahead
      last_now = ctx_.now;
      ctx_.state = {robot.pose(), robot.speed(), robot.steeringAngle()};
      ctx_.motion.add(ctx_.now, ctx_.state.pose.position());  // IsStuck reads it
      res.distance += (ctx_.state.pose.position() - last_position).norm();
      last_position = ctx_.state.pose.position();
      if (ctx_.now - t0 >= options_.max_sim_time) {
        res.outcome = "timeout";
        res.reason =
            "the mission's time limit of " + std::to_string(static_cast<long>(options_.max_sim_time)) + " s ran out";
        ctx_.log(res.reason);
        break;
      }
      if (options_.stop_requested && options_.stop_requested()) {
        res.outcome = "aborted";
        res.reason = "stopped on request (a signal or the operator)";
        ctx_.log(res.reason);
        break;
      }
      // Sensing.
      res.scans += mapScans(robot, &res.times);
      std::vector<Pose2> seen;
      if (!ctx_.holding())  // a held trolley blocks the camera: its silence means nothing
        for (const hw::TrolleyDetection& d : robot.detections()) seen.push_back(d.pose);
      const skills::TrolleyRegistry::Observation obs =
          ctx_.trolleys.observe(seen, ctx_.now, ctx_.mapper.map().proposals);
      for (const auto& [trolley, proposal] : obs.confirmed) {
        ctx_.mapper.judgeProposal(proposal, world_model::ProposalState::kTrolley);
        ctx_.log("proposal " + std::to_string(proposal) + " confirmed: trolley " + std::to_string(trolley));
      }
      for (const auto& k : ctx_.trolleys.trolleys())
        if (k.sightings == 1 && k.last_seen == ctx_.now && k.proposal < 0)
          ctx_.log("trolley " + std::to_string(k.id) + " seen by the camera");
      ctx_.trolleys_in_view.clear();
      for (int id : obs.in_view)  // a trolley put off until later does not interrupt the mission
        if (ctx_.trolleys.find(id) && !ctx_.memory.trolleyPutOff(id, ctx_.now)) ctx_.trolleys_in_view.push_back(id);
      // Deciding.
      // (With a mapping latency the first scan is mapped a period late: the
      // tree waits for it, the nodes plan on the map.)
      if (ctx_.now + 1e-9 >= next_tick && (!pipeline_ || ctx_.mapper.map().scans > 0)) {
        next_tick += 1.0 / options_.tick_rate;
        const auto t = std::chrono::steady_clock::now();
        try {
          status = tree_.tickOnce();
        } catch (const std::exception& e) {  // the tree has halted itself
          status = bt::NodeStatus::IDLE;
          res.outcome = "error";
          res.reason = e.what();
          ctx_.log(std::string("error: ") + e.what());
          break;
        }
        res.times.tick.push_back(msSince(t));
        ++res.ticks;
        if (status == bt::NodeStatus::SUCCESS) {
          // Exploration is finished when no open frontier is left; what else the
          // tree leaves (proposals, trolleys) is its own choice (explore_only).
          const bool finished = ctx_.openFrontiers() == 0 && !ctx_.holding();
          res.outcome = finished ? "complete" : "incomplete";
          if (!finished) {
            char buf[200];
            std::snprintf(buf, sizeof buf,
                          "the tree succeeded with exploration unfinished: %d open frontiers (%d pending proposals, "
                          "%d trolleys left%s)",
                          ctx_.openFrontiers(), ctx_.pendingProposals(), ctx_.trolleysLeft(),
                          ctx_.holding() ? ", one held" : "");
            res.reason = buf;
          }
          break;
        }
        if (status == bt::NodeStatus::FAILURE) {
          res.outcome = "gave_up";
          res.reason =
              "the tree failed" + (ctx_.events.empty() ? std::string() : "; last event: " + ctx_.events.back().what);
          break;
        }
      }
      // Acting.
      const auto tc = std::chrono::steady_clock::now();
      skills::ControlCommand cmd;
      if (ctx_.navigator.status() == skills::Navigator::Status::kFollowing)
        ctx_.navigator.step(ctx_.mapper.map(), ctx_.state, ctx_.now, &cmd);
      if (safety_scan_ && safety_holding_ != ctx_.holding()) prepareSafetyPoints(*safety_scan_);
      if (unsafe(cmd)) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "safety stop at (%.2f, %.2f, %.2f), command %.2f m/s, in %s", ctx_.state.pose.x,
                      ctx_.state.pose.y, ctx_.state.pose.yaw, cmd.speed, ctx_.active_node.c_str());
        if (ctx_.now - last_stop_log_ > 2.0) ctx_.log(buf);
        last_stop_log_ = ctx_.now;
        const double wanted_speed = cmd.speed;
        cmd = {0.0, cmd.steer};
        ++res.safety_stops;
        const bool give_up = stops_.stop(ctx_.now, period_);
        res.safety_stop_episodes = stops_.episodes();
        if (ctx_.tracing() && stops_.newEpisode()) {
          const Polygon2 footprint =
              transformPolygon(ctx_.state.pose, skills::vehicleGeometryOf(ctx_.model, ctx_.holding()).footprint());
          // The return nearest the footprint: what the map may lack.
          Vec2 nearest(std::nan(""), std::nan(""));
          const double best = footprintDistance(footprint, safety_points_, &ctx_.safety_ignore, 1.0, &nearest);
          char line[320];
          std::snprintf(
              line, sizeof line,
              "stop t=%.2f pose (%.2f, %.2f, %.2f) v %.2f steer %.2f cmd (%.2f, %.2f) clearance %.3f to (%.2f, "
              "%.2f) node %s",
              ctx_.now, ctx_.state.pose.x, ctx_.state.pose.y, ctx_.state.pose.yaw, ctx_.state.speed, ctx_.state.steer,
              wanted_speed, cmd.steer, best, nearest.x(), nearest.y(), ctx_.active_node.c_str());
          ctx_.trace(line);
        }
        // Waiting longer helps nothing (the stall timer used to re-plan into
        // the same return after 5 s, four times): the navigation fails, and
        // the tree backs up or re-plans from here.
        if (give_up && ctx_.navigator.status() == skills::Navigator::Status::kFollowing) {
          const double patience = ctx_.skills.mission.safety_stop_patience;
          std::snprintf(buf, sizeof buf,
                        "stopped by the safety check for %.1f s of %.1f s: a return within %.0f cm ahead", patience,
                        2.0 * patience, 100.0 * ctx_.skills.mission.safety_margin);
          ctx_.navigator.abort(buf);
          ctx_.log(std::string(buf) + ", in " + ctx_.active_node);
        }
      }
      res.times.control.push_back(msSince(tc));
      if (ctx_.tracing() && (trace_count_++ % 20) == 0) {
        char line[320];
        std::snprintf(line, sizeof line,
                      "state t=%.2f pose (%.2f, %.2f, %.2f) v %.2f steer %.2f nav %s cmd (%.2f, %.2f) node %s path %zu",
                      ctx_.now, ctx_.state.pose.x, ctx_.state.pose.y, ctx_.state.pose.yaw, ctx_.state.speed,
                      ctx_.state.steer, skills::toString(ctx_.navigator.status()), cmd.speed, cmd.steer,
                      ctx_.active_node.c_str(), ctx_.navigator.path().size());
        ctx_.trace(line);
      }
      robot.command({cmd.speed, cmd.steer});
      const auto ts = std::chrono::steady_clock::now();
      robot.step();
      ++period_index_;
      res.times.robot_step.push_back(msSince(ts));
      if (after_period) after_period(ctx_);
      if (options_.progress_period > 0.0 && ctx_.now >= next_progress && options_.sink) {
        next_progress += options_.progress_period;
        int seen_n = 0, collected = 0;
        for (const auto& k : ctx_.trolleys.trolleys()) {
          ++seen_n;
          collected += k.state == skills::KnownTrolley::State::kCollected;
        }
        char line[400];
        std::snprintf(line, sizeof line,
                      "t = %6.0f s  %s  trolleys seen %d collected %d  frontiers %d  proposals %d  [%s]", ctx_.now - t0,
                      progress ? progress().c_str() : "", seen_n, collected, ctx_.openFrontiers(),
                      ctx_.pendingProposals(), ctx_.active_node.c_str());
        options_.sink->progress(line);
      }
    }
  } catch (const std::exception& e) {
    // Outside the tree (the navigator's step, the mapper): the same ending as
    // a node's error, with its report.
    res.outcome = "error";
    res.reason = e.what();
    ctx_.log(std::string("error: ") + e.what());
  }
  if (status == bt::NodeStatus::RUNNING) tree_.haltTree();
  robot.command({0.0, 0.0});
  res.sim_time = robot.clock().now() - t0;
  res.node_counts = node_counts_;
  res.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  return res;
}

}  // namespace trolleybot::nodes
