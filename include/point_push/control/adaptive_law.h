// The adaptive law — beyond the thesis, its Sec. 4.4's future work ("online estimation techniques
// to enable the feedback control law to be updated"). Every control step the pose goes to a
// SideFrictionEstimator (friction_estimator.h). While it sees no disturbance, the table law
// decides (Sec. 4.2; without a table, the optimizer from the start). From the first estimate
// outside the dead band on, for the rest of the push, the time-optimal problem is solved every
// replan_period from the measured pose on the body with the current estimate, as if it would last
// (warm-started, the plan followed between solves, loops as in ReplanningLaw). A loop is planned
// only when no direct approach comes within the goal tolerances on the estimated body nor on the
// nominal one (the disturbance may end any moment).
//
// On the robot the poses are the laser tracker's (noisy, 10 Hz, with unmatched scans), not the
// control step's: with `laser_poses` the estimate comes from the poses given to observe() at their
// stamps, through LaserFrictionEstimator (laser_friction_estimator.h), and the table phase ends
// only when its FrictionGate opens (|c| outside the gate's dead band with a confidence that noise
// alone does not reach). status() is what a node publishes: estimate, confidence, phase.
#pragma once

#include <atomic>
#include <future>
#include <memory>
#include <string>

#include "point_push/control/async_replanning_law.h"
#include "point_push/control/feedback_table.h"
#include "point_push/control/friction_estimator.h"
#include "point_push/control/laser_friction_estimator.h"
#include "point_push/control/replanning_law.h"
#include "point_push/control/table_law.h"

namespace point_push {

struct AdaptiveLawParams {
  double replan_period = 0.25;  ///< [s] between Ipopt solves once replanning
  bool allow_loops = true;      ///< as ReplanningLaw's
  double loop_lead_in = 0.0;    ///< [m] ReplanQuery::loop_lead_in
  /// Estimates |c| below this are taken as none (friction_estimator.h; c = 0.05 is 5 % more
  /// friction on one side): the table law stays in charge, and no body is rebuilt for noise.
  double dead_band = 0.05;
  SideFrictionEstimatorParams estimator;  ///< run at the law's task speed
  /// Estimate from the poses given to observe() (the laser tracker's) instead of decide()'s:
  /// LaserFrictionEstimator, and the table phase ends when `gate` opens.
  bool laser_poses = false;
  LaserFrictionEstimatorParams laser_estimator;  ///< with laser_poses
  FrictionGateParams gate;                       ///< with laser_poses
  /// Plan on the body with its contact where the tip is (observeContact(), low-passed over
  /// offset_filter, within +-laser_estimator.max_offset), and estimate c on it (laser_poses,
  /// laser_estimator.max_offset > 0 is then required). In the world the tip slides along the
  /// face in a loop, 1-5 cm; 1 cm turns the default box as c = 0.14 would.
  bool contact_offset = false;
  double offset_filter = 1.0;  ///< [s] time constant of the offset's low-pass
  /// Re-plan on a worker thread (AsyncPlanFollower, async_replanning_law.h) so that decide()
  /// never waits for Ipopt: the controller node's setting. Until the first plan arrives the table
  /// law (or phi = 0 without a table) decides. Off: each re-plan is solved inside decide(), which
  /// keeps model runs reproducible.
  bool asynchronous = false;
  double deadline = 0.25;  ///< [s] with asynchronous: wall-clock limit of one re-plan
  /// With a table: at the first decide(), one direct plan (the planner's t_f limit) from the box
  /// to the goal; if it does not come within the goal tolerances the table cannot deliver from
  /// there either, and the law re-plans (with loops) from then on. With asynchronous the solve
  /// runs on its own thread (the table law decides meanwhile), limited to probe_time_limit.
  bool check_direct = false;
  double probe_time_limit = 1.0;  ///< [s] wall clock, of that solve
  std::string validate() const;   ///< what is wrong, or empty
};

/// What the adaptive law is doing, for a node to publish.
struct AdaptiveLawStatus {
  double estimate = 0.0;    ///< the one-sided excess c (friction_estimator.h), 0 until a fit
  double sigma = 0.0;       ///< its standard error (laser_poses; 0 otherwise)
  double confidence = 0.0;  ///< |c| / sigma (laser_poses; 0 otherwise)
  double spread = 0.0;      ///< the support spread s in use (laser_poses with max_spread; else 0)
  /// laser_poses: the gate has opened (a disturbance is seen); the next decide() leaves the table
  /// phase. Without laser_poses: as replanning.
  bool disturbance_seen = false;
  bool replanning = false;  ///< left the table phase: the optimizer decides
  /// The law in use now: "table" (the thesis's table, no disturbance seen) or "replan".
  std::string phase;
};

class AdaptiveLaw : public PushLaw {
 public:
  /// Keeps references to `planner` (nominal body, solver options) and `table` (may be null).
  /// Throws BodyError for segments < 1 or bad params.
  AdaptiveLaw(const PushPlanner& planner, const PushControllerParams& p,
              const Eigen::Vector3d& goal, int segments, const AdaptiveLawParams& params = {},
              const FeedbackTable* table = nullptr);
  PushDecision decide(double t, const Eigen::Vector3d& box) override;
  void reset() override;
  /// Plans and the estimator's window are dropped (the window would span the pause), the direct
  /// reach from the box's new pose is checked again (check_direct); a disturbance once seen and
  /// the body re-planned on are kept.
  void resume() override;
  std::string name() const override { return "adaptive"; }
  /// The current estimate of the one-sided friction excess c (0 until a fit), and whether the law
  /// has left the table phase.
  double estimate() const { return laser_ ? laser_->estimate().excess : estimator_.estimate(); }
  bool replanning() const { return replanning_; }
  /// With laser_poses: a pose the tracker measured (matched in a scan, not predicted) at time t
  /// [s] on decide()'s clock (since the push began), increasing. Refits the estimate and feeds the
  /// gate; the phase changes at the next decide(). ControlError without laser_poses or for a
  /// non-finite pose or a time that does not increase.
  void observe(double t, const Eigen::Vector3d& box) override;
  void observeContact(double offset) override { measured_offset_ = offset; }
  AdaptiveLawStatus status() const;
  /// Cancels the direct-plan check if it is still running, and waits for its thread.
  ~AdaptiveLaw() override;

 private:
  /// check_direct: starts the solve, or takes its answer (switching to re-planning if it does not
  /// reach the goal).
  void checkDirect(const Eigen::Vector3d& box);
  const PushPlanner& planner_;
  AdaptiveLawParams params_;
  std::unique_ptr<TableLaw> table_law_;  ///< null without a table
  PlanFollower follower_;
  std::unique_ptr<AsyncPlanFollower> async_;  ///< with asynchronous
  SideFrictionEstimator estimator_;
  std::unique_ptr<LaserFrictionEstimator> laser_;  ///< with laser_poses
  FrictionGate gate_;
  bool replanning_;  ///< a disturbance has been seen: the optimizer decides from then on
  double last_phi_ = 0.0;
  double excess_ = 0.0;           ///< the excess body_ was built with
  double spread_ = 0.0;           ///< the support spread spread_body_ and body_ were built with
  double measured_offset_ = 0.0;  ///< the latest observeContact()
  double offset_ = 0.0;           ///< its low-pass (contact_offset)
  double offset_t_ = NAN;         ///< [s] decide()'s time of offset_
  Body body_;
  Body spread_body_;  ///< the nominal body with spread_ (withSupportSpread)
  PushControllerParams p_;
  Eigen::Vector3d goal_;
  bool direct_checked_ = false;
  std::shared_ptr<std::atomic<bool>> probe_cancel_;
  std::future<PlanResult> probe_;  ///< the direct-plan check in flight (asynchronous)
};

}  // namespace point_push
