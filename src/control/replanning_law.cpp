#include "point_push/control/replanning_law.h"

#include <algorithm>
#include <cmath>

namespace point_push {

PlanFollower::PlanFollower(const PushControllerParams& p, const Eigen::Vector3d& goal, int segments,
                           double replan_period, bool allow_loops)
    : p_(p), goal_(goal), segments_(segments), replan_period_(replan_period), allow_loops_(allow_loops) {
  if (segments < 1 || !(replan_period > 0.0)) throw ControlError("replanning law: needs segments >= 1 and a period > 0");
}

void PlanFollower::reset() {
  solved_at_ = -std::numeric_limits<double>::infinity();
  angles_.clear();
  final_time_ = 0.0;
  warm_.clear();
}

PushDecision PlanFollower::step(const Body& body, const PlannerOptions& options, const Body* optimistic, double t,
                                const Eigen::Vector3d& pose) {
  PushDecision d;
  d.at_goal = atGoal(pose, goal_, p_);
  d.inside_table = true;
  if (t - solved_at_ >= replan_period_ - 1e-9) {
    PlanRequest r;
    r.start = pose;
    r.goal = goal_;
    r.task = p_.task;
    r.task.segments = segments_;
    r.warm_start = warm_;
    const PlannerOptions& o = options;
    PlannerOptions loops = o;
    loops.max_final_time = 0.0;  // the planner's automatic limit, 20 (d + 1 m) / v: room for loops
    // Inside a loop (the plan followed is longer than the direct limit) the loop is re-planned
    // first, one solve instead of three; a faster direct approach that has appeared near it would
    // be its optimum too (a local solver: not guaranteed), and the direct solves follow if it fails.
    const bool in_loop = allow_loops_ && options.max_final_time > 0.0 && warm_.size() == size_t(segments_) + 1 &&
                         warm_.back() > options.max_final_time;
    PlanResult plan = PushPlanner(body, in_loop ? loops : o).plan(r);
    // A loop around the goal only when no direct approach (the options' own t_f limit) comes
    // within the goal tolerances — on `body`, nor on the `optimistic` body if one is given: the
    // loop is a commitment.
    auto nearMiss = [&](const PlanResult& q) {
      return q.terminal_error.head<2>().norm() <= p_.goal_position_tolerance &&
             std::abs(q.terminal_error(2)) <= p_.goal_angle_tolerance;
    };
    if (in_loop && !plan.success) plan = PushPlanner(body, o).plan(r);
    if (!plan.success && !nearMiss(plan) && allow_loops_ && o.max_final_time > 0.0) {
      bool direct = false;
      if (optimistic) {
        const PlanResult q = PushPlanner(*optimistic, o).plan(r);
        direct = q.success || nearMiss(q);
      }
      if (!direct) {
        PlanResult loop = PushPlanner(body, loops).plan(r);
        if (loop.success) plan = std::move(loop);
      }
    }
    solved_at_ = t;
    angles_ = plan.angles;
    final_time_ = plan.final_time;
    // Warm start for the next solve: the same plan a period later (angles kept, final time shortened).
    warm_.clear();
    if (plan.success) {
      warm_ = plan.angles;
      warm_.push_back(std::max(plan.final_time - replan_period_, 0.5 * plan.final_time));
    }
  }
  // Between solves the plan itself is followed (its segments may be shorter than the period near
  // the goal); past its end, its last angle.
  double phi = 0.0;
  if (!angles_.empty() && final_time_ > 0.0) {
    const double segment = final_time_ / angles_.size();
    phi = angles_[std::min(angles_.size() - 1, static_cast<size_t>((t - solved_at_) / segment))];
  }
  d.phi = std::clamp(phi, -p_.task.max_angle, p_.task.max_angle);
  return d;
}

ReplanningLaw::ReplanningLaw(const PushPlanner& planner, const PushControllerParams& p, const Eigen::Vector3d& goal,
                             int segments, double replan_period, bool allow_loops)
    : planner_(planner), follower_(p, goal, segments, replan_period, allow_loops) {}

PushDecision ReplanningLaw::decide(double t, const Eigen::Vector3d& box) {
  return follower_.step(planner_.body(), planner_.options(), nullptr, t, box);
}

}  // namespace point_push
