// Re-planning that never blocks the control loop (beyond the thesis): the re-plans of
// ReplanningLaw (replanning_law.h) solved on a worker thread — a pool of one — while the caller's
// control step (the controller node's 40 Hz timer, or runClosedLoop) returns at once, following
// the plan it has (or, before the first plan arrives, the caller's fallback: the table law).
//
// A solve's answer arrives late: the box has moved on under the old plan meanwhile. So before it
// is used, the plan's predicted pose at the time of use — the plan runs from the pose and time
// the solve started from — is compared with the pose measured now; beyond the stated tolerances
// the plan started from a state the box is no longer on its way through, and it is discarded and
// the re-plan asked again from the pose now. Every solve carries the goal and the body it was
// for, and the push (reset() / setGoal() begin a new one) it belongs to: an answer for anything
// else is never used. Each solve has a wall-clock deadline (ReplanQuery::deadline, passed to the
// planner's time limit); a solve stopped by it is not used. The warm start is the plan being
// followed, shifted to the solve's start.
//
// For reproducible results on the model (tests, the CLI), `wait_for_solve` makes each step wait
// for the solve it asked for: with no deadline the law is then ReplanningLaw, step for step.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "point_push/control/feedback_table.h"
#include "point_push/control/replanning_law.h"
#include "point_push/control/table_law.h"

namespace point_push {

struct AsyncReplanParams {
  double replan_period =
      0.25;                  ///< [s] of the law's time between solve requests (as ReplanningLaw's)
  bool allow_loops = false;  ///< as ReplanningLaw's
  /// [s] wall-clock limit of one solve (0: none). One period by default: by then the next solve,
  /// from a fresher pose, is due anyway. Results then depend on the machine's speed; for
  /// reproducible runs set 0 and wait_for_solve.
  double deadline = 0.25;
  /// Each step waits for the solve it asks for (deterministic: for tests and model runs). Off on
  /// the robot: the step never waits.
  bool wait_for_solve = false;
  /// [m], [rad] how far the pose measured when a solve's answer is used may lie from the pose
  /// the plan predicts for that time. Half the goal tolerances (PushControllerParams' 2 cm,
  /// 0.05 rad): a plan adopted within them still brings the box inside the goal tolerances if
  /// followed, and the next periodic re-plan corrects the rest. At 0.1 m/s a late answer that
  /// was right drifts from the measured pose by far less: the old and the new plan differ over a
  /// solve's 20-60 ms by millimetres.
  double stale_position_tolerance = 0.01;
  double stale_angle_tolerance = 0.025;
  double loop_lead_in = 0.0;     ///< [m] ReplanQuery::loop_lead_in
  std::string validate() const;  ///< what is wrong, or empty
};

/// What became of the solves (for logs and tests).
struct AsyncReplanStats {
  int submitted = 0;  ///< solves handed to the worker
  int used = 0;       ///< answers followed
  int stale = 0;      ///< answers discarded: the box is no longer where the plan puts it now
  int foreign = 0;    ///< answers discarded: for another goal, body or push
  int failed = 0;  ///< answers discarded: stopped by the deadline or cancel, or an invalid request
};

/// The re-plan on the worker thread; the default is solveReplan. Tests replace it (a solve that
/// blocks until released).
using ReplanSolver = std::function<PlanResult(const ReplanQuery&, const std::atomic<bool>* cancel)>;

/// PlanFollower's step without the wait: the same arguments, the solve on a worker thread.
class AsyncPlanFollower {
 public:
  /// Throws ControlError for segments < 1 or bad params. Starts the worker thread.
  AsyncPlanFollower(const PushControllerParams& p, const Eigen::Vector3d& goal, int segments,
                    const AsyncReplanParams& params, ReplanSolver solver = solveReplan);
  /// Cancels a solve in flight and joins the worker (waits for the solver to return).
  ~AsyncPlanFollower();
  AsyncPlanFollower(const AsyncPlanFollower&) = delete;
  AsyncPlanFollower& operator=(const AsyncPlanFollower&) = delete;

  /// The decision at t [s] for `pose`: takes a finished solve's answer (if it is for this goal,
  /// body and push, was not stopped, and is not stale), asks for a new solve on `body` with
  /// `options` (and `optimistic`, as PlanFollower) when a period has passed since the last one
  /// and none is in flight, and follows the plan it has. Returns without waiting for the worker
  /// (unless wait_for_solve). Without a plan yet, phi = 0 and following() is false.
  PushDecision step(const Body& body, const PlannerOptions& options, const Body* optimistic,
                    double t, const Eigen::Vector3d& pose);
  /// A plan is being followed (false: none has arrived yet; the caller's fallback should decide).
  bool following() const { return !angles_.empty(); }
  /// A solve is in flight (asked for, its answer not yet taken by step()).
  bool solving() const { return in_flight_; }
  /// Blocks until the solve in flight (if any) has finished; its answer is taken by the next
  /// step(). For tests and shutdown, never the control loop.
  void waitForSolve();
  /// A new push to `goal`: the plan is dropped, a solve in flight cancelled (its answer, when it
  /// comes, is foreign).
  void setGoal(const Eigen::Vector3d& goal);
  /// A new push to the same goal (as PlanFollower::reset); statistics are kept.
  void reset();
  const AsyncReplanStats& stats() const { return stats_; }
  const Eigen::Vector3d& goal() const { return goal_; }

 private:
  /// What a solve was for: an answer is used only for the same.
  struct Tag {
    std::uint64_t push = 0;  ///< reset() and setGoal() count pushes
    Eigen::Vector3d goal = Eigen::Vector3d::Zero();
    std::string body;  ///< Body::canonicalDescription()
    bool operator==(const Tag& o) const {
      return push == o.push && goal == o.goal && body == o.body;
    }
  };
  struct Job {
    ReplanQuery query;
    Tag tag;
    double t0;  ///< [s] law time of the pose the solve started from: the plan's time origin
  };
  struct Finished {
    Job job;
    PlanResult plan;
  };

  void run();  ///< the worker thread
  void submit(ReplanQuery query, const Tag& tag, double t);
  void consider(Finished f, const Tag& now, double t, const Eigen::Vector3d& pose);
  void newPush();

  PushControllerParams p_;
  Eigen::Vector3d goal_;
  int segments_;
  AsyncReplanParams params_;
  ReplanSolver solver_;
  AsyncReplanStats stats_;

  // The caller's thread only.
  std::uint64_t push_ = 0;
  bool in_flight_ = false;
  bool resolve_now_ = false;  ///< an answer was discarded: ask again without waiting for the period
  double requested_at_ = -std::numeric_limits<double>::infinity();
  std::vector<double> angles_;  ///< the plan followed (empty: none)
  double final_time_ = 0.0;
  double plan_t0_ = 0.0;       ///< [s] law time the followed plan starts at
  bool plan_reached_ = false;  ///< it reached the goal: a warm start for the next solve

  // Shared with the worker, under mutex_.
  std::mutex mutex_;
  std::condition_variable cv_;
  std::optional<Job> job_;
  std::optional<Finished> done_;
  bool stop_ = false;
  std::atomic<bool> cancel_{false};
  std::thread worker_;  ///< last: started once everything above exists
};

/// ReplanningLaw without the wait, as a PushLaw: re-plans on the planner's body and options,
/// the table law (if a table is given) until the first plan arrives, else phi = 0.
class AsyncReplanningLaw : public PushLaw {
 public:
  /// Keeps references to `planner` and `table` (may be null). Throws ControlError as
  /// AsyncPlanFollower.
  AsyncReplanningLaw(const PushPlanner& planner, const PushControllerParams& p,
                     const Eigen::Vector3d& goal, int segments,
                     const AsyncReplanParams& params = {}, const FeedbackTable* table = nullptr,
                     ReplanSolver solver = solveReplan);
  PushDecision decide(double t, const Eigen::Vector3d& box) override;
  void reset() override;
  std::string name() const override { return "replan-async"; }
  /// A new push to `goal` (a solve in flight for the old one is never used).
  void setGoal(const Eigen::Vector3d& goal);
  const AsyncPlanFollower& follower() const { return follower_; }
  void waitForSolve() { follower_.waitForSolve(); }

 private:
  const PushPlanner& planner_;
  PushControllerParams p_;
  const FeedbackTable* table_;
  std::unique_ptr<TableLaw> table_law_;  ///< null without a table
  AsyncPlanFollower follower_;
};

}  // namespace point_push
