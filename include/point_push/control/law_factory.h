// The pushing law of one push, by name (the controller's ~law, the episode runner's --law): one
// place that turns "table", "replan" or "adaptive" and their settings into a PushLawFactory for
// PushSupervisor, so that the controller node and the ROS-free physics-world runs
// (campaign/episode.h) push with the same law.
#pragma once

#include <string>

#include "point_push/control/feedback_table.h"
#include "point_push/control/push_controller.h"
#include "point_push/control/push_supervisor.h"
#include "point_push/planning/push_planner.h"

namespace point_push {

struct LawSettings {
  /// "table" (the thesis's feedback table, within its domain), "replan" (Ipopt re-planning,
  /// AsyncReplanningLaw) or "adaptive" (AdaptiveLaw on laser poses: friction estimated online,
  /// then re-planning on the estimate).
  std::string law = "adaptive";
  double replan_period = 0.25;  ///< [s] between re-plans
  double deadline = 0.25;       ///< [s] wall-clock limit of one re-plan (0: none, with synchronous)
  bool allow_loops = true;      ///< plan a loop when no direct approach reaches the goal
  /// [m] a loop comes round to the pose this far behind the goal, lined up with it, and the direct
  /// approach takes over from there (ReplanQuery::loop_lead_in; 0: loops onto the goal). Off by
  /// default: 0.5 m delivers more of the campaign's episodes (doc/control.md, "The randomized
  /// campaign"), but brings the box in from the lead-in less precisely: the thesis's Fig. 4.8
  /// case from A ends at its goal-line crossing 3 cm off, outside that case's 2 cm, and taking
  /// such a near miss round again (SupervisorParams::near_miss_loops) loses the sustained +50 %
  /// case from A to the time limit.
  double loop_lead_in = 0.0;
  /// The adaptive law's second estimated parameter, the support friction spread s
  /// (withSupportSpread, LaserFrictionEstimatorParams::max_spread): searched in
  /// [-support_spread, support_spread]; 0: the one-sided excess c alone.
  double support_spread = 0.0;
  double spread_window = 30.0;  ///< [s] LaserFrictionEstimatorParams::spread_window
  double spread_prior = 0.3;    ///< LaserFrictionEstimatorParams::spread_prior
  /// The adaptive law plans on, and estimates c on, the body with its contact where the tip is
  /// measured along the face (AdaptiveLawParams::contact_offset), within +-max_offset [m].
  bool contact_offset = false;
  double max_offset = 0.06;  ///< [m] the supervisor's contact_loss_offset
  /// Solve each re-plan inside the control step instead of on the worker thread: for runs faster
  /// than real time (the episode runner), where a wall-clock solve would arrive late in simulated
  /// time. The robot runs false.
  bool synchronous = false;
  std::string validate() const;  ///< what is wrong ("<name>: ..."), or empty
};

/// The re-planning laws' planner options: direct approaches within the table's 30 s t_f limit (a
/// loop gets the planner's automatic limit, solveReplan). The controller node's and the
/// physics-world runs' re-planner.
PlannerOptions replannerOptions();

/// The supervisor's factory for `settings.law` (null for "table": the supervisor's own table law,
/// which bounds goals by the table's domain). Keeps references to `planner` (the nominal body, its
/// options) and `table`. `push` is the supervisor's push parameters; its task is replaced by the
/// table's. The factory throws ControlError for a goal the planner would refuse (distance,
/// coordinates), before the robot moves. Throws ControlError for invalid settings.
PushLawFactory makeLawFactory(const LawSettings& settings, const PushPlanner& planner,
                              const FeedbackTable& table, PushControllerParams push);

}  // namespace point_push
