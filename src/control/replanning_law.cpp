#include "point_push/control/replanning_law.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace point_push {

PlanResult solveReplan(const ReplanQuery& q, const std::atomic<bool>* cancel) {
  using Clock = std::chrono::steady_clock;
  const Clock::time_point began = Clock::now();
  PlanRequest r;
  r.start = q.start;
  r.goal = q.goal;
  r.task = q.p.task;
  r.task.segments = q.segments;
  r.warm_start = q.warm_start;
  PlannerOptions o = q.options;
  PlannerOptions loops = o;
  loops.max_final_time = 0.0;  // the planner's automatic limit, 20 (d + 1 m) / v: room for loops
  // The budget left for the next planner call (its time_limit); false when none is left.
  bool out_of_time = false;
  auto budget = [&](PlannerOptions* opt) {
    if (!(q.deadline > 0.0)) return true;
    const double left = q.deadline - std::chrono::duration<double>(Clock::now() - began).count();
    if (left <= 0.0) return !(out_of_time = true);
    opt->time_limit = left;
    return true;
  };
  // A loop comes round to a lead-in pose loop_lead_in behind the goal, on its heading, rather than
  // to the goal itself: the direct solves, tried first at every re-plan, take over as soon as the
  // goal is reachable, and from behind it, lined up, it is (a time-optimal loop onto the goal would
  // end in a turn, where a body unlike the model comes in off in heading and loops again).
  PlanRequest lead_in = r;
  lead_in.goal.head<2>() -=
      q.loop_lead_in * Eigen::Vector2d(std::cos(q.goal.z()), std::sin(q.goal.z()));
  auto solve = [&](const Body& body, PlannerOptions opt) {
    PlanResult none;
    none.status = PlanStatus::kDeadline;
    none.message =
        "deadline: the re-plan's budget of " + std::to_string(q.deadline) + " s is spent";
    const bool loop = !(opt.max_final_time > 0.0);
    return budget(&opt) ? PushPlanner(body, opt).plan(loop ? lead_in : r, cancel) : none;
  };
  // Inside a loop (the plan followed is longer than the direct limit) the loop is re-planned
  // first, one solve instead of three; a faster direct approach that has appeared near it would
  // be its optimum too (a local solver: not guaranteed), and the direct solves follow if it fails.
  const bool in_loop = q.allow_loops && q.options.max_final_time > 0.0 &&
                       q.warm_start.size() == size_t(q.segments) + 1 &&
                       q.warm_start.back() > q.options.max_final_time;
  PlanResult plan = solve(q.body, in_loop ? loops : o);
  // A stopped solve is the answer: the caller decides what to do without a plan.
  auto stopped = [](const PlanResult& x) {
    return x.status == PlanStatus::kDeadline || x.status == PlanStatus::kCancelled ||
           x.status == PlanStatus::kInvalidRequest;
  };
  // A loop around the goal only when no direct approach (the options' own t_f limit) comes
  // within the goal tolerances — on `body`, nor on the `optimistic` body if one is given: the
  // loop is a commitment.
  auto nearMiss = [&](const PlanResult& x) { return withinGoalTolerances(x.terminal_error, q.p); };
  if (in_loop && !plan.success && !stopped(plan)) plan = solve(q.body, o);
  if (!plan.success && !stopped(plan) && !nearMiss(plan) && q.allow_loops &&
      o.max_final_time > 0.0) {
    bool direct = false;
    if (q.optimistic) {
      const PlanResult x = solve(*q.optimistic, o);
      if (stopped(x)) return x;
      direct = x.success || nearMiss(x);
    }
    if (!direct) {
      PlanResult loop = solve(q.body, loops);
      if (loop.success || stopped(loop)) plan = std::move(loop);
    }
  }
  return plan;
}

std::vector<double> shiftedWarmStart(const std::vector<double>& angles, double final_time,
                                     double elapsed) {
  std::vector<double> warm = angles;
  warm.push_back(std::max(final_time - elapsed, 0.5 * final_time));
  return warm;
}

PlanFollower::PlanFollower(const PushControllerParams& p, const Eigen::Vector3d& goal, int segments,
                           double replan_period, bool allow_loops, double loop_lead_in)
    : p_(p),
      goal_(goal),
      segments_(segments),
      replan_period_(replan_period),
      allow_loops_(allow_loops),
      loop_lead_in_(loop_lead_in) {
  if (segments < 1 || !(replan_period > 0.0))
    throw ControlError("replanning law: needs segments >= 1 and a period > 0");
  if (!(loop_lead_in >= 0.0 && loop_lead_in <= 10.0))
    throw ControlError("replanning law: loop_lead_in must be in [0, 10] m");
}

void PlanFollower::reset() {
  solved_at_ = -std::numeric_limits<double>::infinity();
  angles_.clear();
  final_time_ = 0.0;
  warm_.clear();
}

PushDecision PlanFollower::step(const Body& body, const PlannerOptions& options,
                                const Body* optimistic, double t, const Eigen::Vector3d& pose) {
  PushDecision d;
  d.at_goal = atGoal(pose, goal_, p_);
  d.inside_table = true;
  if (t - solved_at_ >= replan_period_ - 1e-9) {
    ReplanQuery q{body,         optimistic ? std::optional<Body>(*optimistic) : std::nullopt,
                  options,      p_,
                  pose,         goal_,
                  segments_,    allow_loops_,
                  warm_,        0.0,
                  loop_lead_in_};
    const PlanResult plan = solveReplan(q);
    solved_at_ = t;
    angles_ = plan.angles;
    final_time_ = plan.final_time;
    // Warm start for the next solve: the same plan a period later.
    warm_.clear();
    if (plan.success) warm_ = shiftedWarmStart(plan.angles, plan.final_time, replan_period_);
  }
  // Between solves the plan itself is followed (its segments may be shorter than the period near
  // the goal); past its end, its last angle.
  d.phi = followedAngle(angles_, final_time_, t - solved_at_, p_.task.max_angle);
  d.may_recross = allow_loops_ && !warm_.empty();  // warm_: the last solve reached the goal
  d.replanned = true;
  return d;
}

double followedAngle(const std::vector<double>& angles, double final_time, double since,
                     double max_angle) {
  double phi = 0.0;
  if (!angles.empty() && final_time > 0.0) {
    const double segment = final_time / angles.size();
    phi = angles[std::min(angles.size() - 1, static_cast<size_t>(std::max(since, 0.0) / segment))];
  }
  return std::clamp(phi, -max_angle, max_angle);
}

ReplanningLaw::ReplanningLaw(const PushPlanner& planner, const PushControllerParams& p,
                             const Eigen::Vector3d& goal, int segments, double replan_period,
                             bool allow_loops)
    : planner_(planner), follower_(p, goal, segments, replan_period, allow_loops) {}

PushDecision ReplanningLaw::decide(double t, const Eigen::Vector3d& box) {
  return follower_.step(planner_.body(), planner_.options(), nullptr, t, box);
}

}  // namespace point_push
