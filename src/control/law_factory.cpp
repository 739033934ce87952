#include "point_push/control/law_factory.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include "point_push/control/adaptive_law.h"
#include "point_push/control/async_replanning_law.h"
#include "point_push/control/replanning_law.h"

namespace point_push {

std::string LawSettings::validate() const {
  if (law != "table" && law != "replan" && law != "adaptive")
    return "law: must be table, replan or adaptive (got '" + law + "')";
  if (!(replan_period >= 0.025 && replan_period <= 60.0))
    return "replan_period: must be in [0.025, 60] s";
  if (!(deadline >= 0.0 && deadline <= 10.0) || (!synchronous && deadline == 0.0))
    return "deadline: must be in (0, 10] s (0, no limit, only with synchronous solves)";
  if (!(loop_lead_in >= 0.0 && loop_lead_in <= 10.0)) return "loop_lead_in: must be in [0, 10] m";
  if (!(support_spread >= 0.0 && support_spread <= 0.8))
    return "support_spread: must be in [0, 0.8]";
  if (!(spread_window >= 2.0 && spread_window <= 600.0))
    return "spread_window: must be in [2, 600] s";
  if (!(spread_prior > 0.0 && spread_prior <= 10.0)) return "spread_prior: must be in (0, 10]";
  if (!(max_offset > 0.0 && max_offset <= 0.15)) return "max_offset: must be in (0, 0.15] m";
  return "";
}

PlannerOptions replannerOptions() {
  PlannerOptions o;
  o.max_final_time = 30.0;
  return o;
}

PushLawFactory makeLawFactory(const LawSettings& settings, const PushPlanner& planner,
                              const FeedbackTable& table, PushControllerParams push) {
  if (const std::string bad = settings.validate(); !bad.empty())
    throw ControlError("law settings: " + bad);
  if (settings.law == "table") return nullptr;
  push.task = table.info().task;  // as the supervisor: the table's task
  const int segments = push.task.segments;
  AsyncReplanParams async;
  async.replan_period = settings.replan_period;
  async.deadline = settings.deadline;
  async.allow_loops = settings.allow_loops;
  async.loop_lead_in = settings.loop_lead_in;
  async.wait_for_solve = settings.synchronous;
  AdaptiveLawParams adaptive;
  adaptive.replan_period = settings.replan_period;
  adaptive.allow_loops = settings.allow_loops;
  adaptive.loop_lead_in = settings.loop_lead_in;
  adaptive.laser_poses = true;  // the tracker's poses, through PushSupervisor::observe
  adaptive.laser_estimator.max_spread = settings.support_spread;
  adaptive.laser_estimator.spread_window =
      std::max(settings.spread_window, adaptive.laser_estimator.window);
  adaptive.laser_estimator.spread_prior = settings.spread_prior;
  if (settings.contact_offset) {
    adaptive.contact_offset = true;
    adaptive.laser_estimator.max_offset = settings.max_offset;
    adaptive.laser_estimator.max_spread = 0.0;
  }
  adaptive.asynchronous = !settings.synchronous;
  adaptive.deadline = settings.deadline > 0.0 ? settings.deadline : adaptive.deadline;
  adaptive.check_direct = settings.allow_loops;
  const bool is_adaptive = settings.law == "adaptive";
  return [=, &planner, &table](const Eigen::Vector3d& goal, const Eigen::Vector3d& box,
                               bool in_domain) -> std::unique_ptr<PushLaw> {
    // Beyond the table the planner bounds the goals (distance, coordinates): a goal it would
    // refuse is refused now, before the robot moves, not by every re-plan while it pushes.
    PlanRequest request;
    request.start = box;
    request.goal = goal;
    request.task = push.task;
    if (const auto problem = PushPlanner::validate(request))
      throw ControlError("goal: the re-planning law cannot plan from the box to it: " + *problem);
    // Inside the table's domain the table decides (until the first plan arrives, or until a
    // disturbance is seen); beyond it the table's hull fallback is no law at all: the re-planning
    // law from the start (phi = 0 for the few ticks of the first solve).
    const FeedbackTable* t = in_domain ? &table : nullptr;
    if (is_adaptive) {
      // The table law is the adaptive law's undisturbed phase only where it can deliver: from a
      // start no direct plan brings within the goal tolerances, the table's interpolation cannot
      // either, and the law re-plans (with loops) from the start. The law checks at its first
      // decision, on its own thread on the robot: no solve while the goal is accepted.
      return std::make_unique<AdaptiveLaw>(planner, push, goal, segments, adaptive, t);
    }
    return std::make_unique<AsyncReplanningLaw>(planner, push, goal, segments, async, t);
  };
}

}  // namespace point_push
