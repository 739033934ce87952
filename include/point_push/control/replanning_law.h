// Online re-optimisation as a law — a comparison beyond the thesis, not its method: every
// `replan_period` [s] the time-optimal problem (Sec. 3.2) is solved again from the measured pose
// to the goal (the planner's deterministic starts, the previous plan as warm start), and that plan
// is followed until the next solve; when the goal has become unreachable, the closest-approach
// plan. It answers what the table's interpolation costs: the optimizer's own answer from every
// pose the disturbed box reaches. The object is assumed at rest in rotation (omega = 0) at every
// replan, as in the table's pose-only law. The plans keep the planner's options' t_f limit (the
// table's 30 s: no loops around the goal); with `allow_loops`, when that direct approach would
// miss the goal tolerances, the solve is repeated with the planner's automatic limit
// (20 (d + 1 m) / v), which has room for a loop, and while a loop is followed it is re-planned
// first.
#pragma once

#include <atomic>
#include <limits>
#include <optional>
#include <vector>

#include "point_push/control/push_law.h"
#include "point_push/planning/push_planner.h"

namespace point_push {

/// Everything one re-plan needs, by value, so that it can be solved on another thread while the
/// caller's body, options and plan change (async_replanning_law.h).
struct ReplanQuery {
  Body body;                       ///< planned on
  std::optional<Body> optimistic;  ///< see PlanFollower::step
  PlannerOptions
      options;  ///< its t_f limit, tolerances; warm start and time limit are set per call
  PushControllerParams p;  ///< speed, phi_max, the goal tolerances
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();
  int segments = 6;
  bool allow_loops = false;
  std::vector<double> warm_start;  ///< N angles then t_f, or empty
  /// [s] wall-clock budget of the whole re-plan, over all its planner calls (0: none). Past it the
  /// answer has status kDeadline.
  double deadline = 0.0;
  /// [m] a loop is planned to the pose this far behind the goal on its heading (solveReplan);
  /// 0: to the goal
  double loop_lead_in = 0.0;
};

/// The re-plan itself (direct first; a loop only when no direct approach comes within the goal
/// tolerances on `body` nor on `optimistic`; inside a loop, the loop first). The one place the
/// laws call the planner. Stops with kCancelled when `cancel` becomes true.
PlanResult solveReplan(const ReplanQuery& q, const std::atomic<bool>* cancel = nullptr);

/// The warm start for a re-plan `elapsed` [s] after a plan (angles, final time [s]) that reached
/// the goal was solved: the same angles, the final time shortened by `elapsed` (by at most half).
std::vector<double> shiftedWarmStart(const std::vector<double>& angles, double final_time,
                                     double elapsed);

/// The angle of a plan (angles, final time [s]) `since` [s] after its start, clamped to
/// +-max_angle: past its end its last angle, 0 without a plan.
double followedAngle(const std::vector<double>& angles, double final_time, double since,
                     double max_angle);

/// The re-planning step that ReplanningLaw and AdaptiveLaw share: when a period has passed, a new
/// plan from the pose; between solves, the plan followed.
class PlanFollower {
 public:
  /// Throws BodyError for segments < 1 or a period that is not > 0.
  PlanFollower(const PushControllerParams& p, const Eigen::Vector3d& goal, int segments,
               double replan_period, bool allow_loops, double loop_lead_in = 0.0);
  /// The decision at t for `pose`, re-planned on `body` with `options` when due. A loop is planned
  /// only when no direct approach comes within the goal tolerances on `body`, nor on `optimistic`
  /// if given (the nominal body, for a disturbance that may end any moment).
  PushDecision step(const Body& body, const PlannerOptions& options, const Body* optimistic,
                    double t, const Eigen::Vector3d& pose);
  void reset();

 private:
  PushControllerParams p_;
  Eigen::Vector3d goal_;
  int segments_;
  double replan_period_;
  bool allow_loops_;
  double loop_lead_in_;
  double solved_at_ = -std::numeric_limits<double>::infinity();
  std::vector<double>
      angles_;  ///< the last solve's plan (or closest-approach plan), followed until the next
  double final_time_ = 0.0;
  std::vector<double> warm_;  ///< warm start for the next solve
};

class ReplanningLaw : public PushLaw {
 public:
  /// Keeps a reference to `planner` (its body and options). Throws BodyError as PlanFollower.
  ReplanningLaw(const PushPlanner& planner, const PushControllerParams& p,
                const Eigen::Vector3d& goal, int segments, double replan_period,
                bool allow_loops = false);
  PushDecision decide(double t, const Eigen::Vector3d& box) override;
  void reset() override { follower_.reset(); }
  std::string name() const override { return "replan"; }

 private:
  const PushPlanner& planner_;
  PlanFollower follower_;
};

}  // namespace point_push
