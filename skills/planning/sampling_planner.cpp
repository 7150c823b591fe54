#include "skills/planning/sampling_planner.h"

#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/ReedsSheppStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>

#include <cmath>
#include <limits>
#include <memory>

namespace trolleybot::skills {

namespace ob = ompl::base;
namespace og = ompl::geometric;

PlanResult planSampling(const HybridAStar& checker, const Pose2& start, const Pose2& goal,
                        const SamplingPlannerOptions& options) {
  PlanResult r;
  const double margin = checker.options().clearance_margin;
  for (const auto& [pose, what, status] : {std::tuple{start, "start", PlanResult::Status::kStartBlocked},
                                           std::tuple{goal, "goal", PlanResult::Status::kGoalBlocked}}) {
    const double c = checker.footprintClearance(pose);
    if (!(c >= margin)) {
      r.status = status;
      r.reason = std::string("the footprint at the ") + what + " is " + std::to_string(c) +
                 " m from an obstacle, less than the margin " + std::to_string(margin) + " m";
      return r;
    }
  }
  // OMPL logs every solve at INFO; a caller that chose a level keeps it.
  if (ompl::msg::getLogLevel() < ompl::msg::LOG_WARN) ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
  auto space = std::make_shared<ob::ReedsSheppStateSpace>(checker.turningRadius());
  const DistanceField& f = checker.distanceField();
  ob::RealVectorBounds bounds(2);
  bounds.setLow(0, f.origin().x());
  bounds.setHigh(0, f.origin().x() + f.width() * f.resolution());
  bounds.setLow(1, f.origin().y());
  bounds.setHigh(1, f.origin().y() + f.height() * f.resolution());
  space->setBounds(bounds);
  og::SimpleSetup ss(space);
  ss.setStateValidityChecker([&](const ob::State* s) {
    const auto* se = s->as<ob::SE2StateSpace::StateType>();
    return checker.footprintClearance({se->getX(), se->getY(), se->getYaw()}) >= margin;
  });
  ss.getSpaceInformation()->setStateValidityCheckingResolution(options.check_resolution / space->getMaximumExtent());
  ob::ScopedState<ob::SE2StateSpace> s(space), g(space);
  s->setXY(start.x, start.y);
  s->setYaw(start.yaw);
  g->setXY(goal.x, goal.y);
  g->setYaw(goal.yaw);
  ss.setStartAndGoalStates(s, g, options.goal_tolerance);
  if (options.kind == SamplingPlannerOptions::Kind::kRrtStar)
    ss.setPlanner(std::make_shared<og::RRTstar>(ss.getSpaceInformation()));
  else
    ss.setPlanner(std::make_shared<og::BITstar>(ss.getSpaceInformation()));
  const ob::PlannerStatus st = ss.solve(options.seconds);
  if (st != ob::PlannerStatus::EXACT_SOLUTION) {
    r.status = PlanResult::Status::kBudgetExhausted;
    r.reason = "no path within " + std::to_string(options.seconds) + " s";
    return r;
  }
  og::PathGeometric path = ss.getSolutionPath();
  path.interpolate(std::max<unsigned>(2, static_cast<unsigned>(std::ceil(path.length() / 0.1)) + 1));
  r.min_clearance = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < path.getStateCount(); ++i) {
    const auto* se = path.getState(i)->as<ob::SE2StateSpace::StateType>();
    PathPose q{{se->getX(), se->getY(), se->getYaw()}, false};
    if (!r.path.empty()) {
      // Driven backwards into this pose: the motion opposes the heading.
      const Vec2 d = q.pose.position() - r.path.back().pose.position();
      q.reverse = d.dot(Vec2(std::cos(q.pose.yaw), std::sin(q.pose.yaw))) < 0.0;
      r.length += d.norm();
    }
    r.min_clearance = std::min(r.min_clearance, checker.footprintClearance(q.pose));
    r.path.push_back(q);
  }
  r.status = PlanResult::Status::kFound;
  return r;
}

}  // namespace trolleybot::skills
