#include "point_push/control/async_replanning_law.h"

#include <cmath>
#include <exception>

namespace point_push {

std::string AsyncReplanParams::validate() const {
  if (!(replan_period > 0.0) || !std::isfinite(replan_period))
    return "replan_period: must be > 0 [s]";
  if (!(deadline >= 0.0) || !std::isfinite(deadline)) return "deadline: must be >= 0 [s] (0: none)";
  if (!(stale_position_tolerance > 0.0) || !std::isfinite(stale_position_tolerance))
    return "stale_position_tolerance: must be > 0 [m]";
  if (!(stale_angle_tolerance > 0.0) || !std::isfinite(stale_angle_tolerance))
    return "stale_angle_tolerance: must be > 0 [rad]";
  if (!(loop_lead_in >= 0.0 && loop_lead_in <= 10.0)) return "loop_lead_in: must be in [0, 10] m";
  return "";
}

namespace {

AsyncReplanParams checked(const AsyncReplanParams& a, int segments) {
  if (segments < 1) throw ControlError("async replanning law: needs segments >= 1");
  if (const std::string bad = a.validate(); !bad.empty())
    throw ControlError("async replanning law: " + bad);
  return a;
}

// The plan's predicted pose `since` [s] after its start, linear between its RK4 samples; past its
// end its last pose. Nullopt without a path to read it from.
std::optional<Eigen::Vector3d> predictedPose(const std::vector<Eigen::Vector4d>& path,
                                             double since) {
  if (path.empty()) return std::nullopt;
  if (since <= path.front()(0)) return path.front().tail<3>();
  for (size_t k = 1; k < path.size(); ++k) {
    if (since <= path[k](0)) {
      const double span = path[k](0) - path[k - 1](0);
      const double w = span > 0.0 ? (since - path[k - 1](0)) / span : 1.0;
      Eigen::Vector3d a = path[k - 1].tail<3>(), b = path[k].tail<3>();
      b(2) =
          a(2) + std::remainder(b(2) - a(2), 2 * M_PI);  // headings may be wrapped between samples
      return Eigen::Vector3d(a + w * (b - a));
    }
  }
  return path.back().tail<3>();
}

bool stopped(PlanStatus s) {
  return s == PlanStatus::kDeadline || s == PlanStatus::kCancelled ||
         s == PlanStatus::kInvalidRequest;
}

}  // namespace

AsyncPlanFollower::AsyncPlanFollower(const PushControllerParams& p, const Eigen::Vector3d& goal,
                                     int segments, const AsyncReplanParams& params,
                                     ReplanSolver solver)
    : p_(p),
      goal_(goal),
      segments_(segments),
      params_(checked(params, segments)),
      solver_(std::move(solver)) {
  if (!solver_) throw ControlError("async replanning law: no solver");
  worker_ = std::thread([this] { run(); });
}

AsyncPlanFollower::~AsyncPlanFollower() {
  {
    std::lock_guard<std::mutex> l(mutex_);
    stop_ = true;
    cancel_ = true;
  }
  cv_.notify_all();
  worker_.join();
}

void AsyncPlanFollower::run() {
  std::unique_lock<std::mutex> l(mutex_);
  for (;;) {
    cv_.wait(l, [&] { return stop_ || job_.has_value(); });
    if (stop_) return;
    Job job = std::move(*job_);
    job_.reset();
    l.unlock();
    PlanResult plan;
    try {
      plan = solver_(job.query, &cancel_);
    } catch (const std::exception& e) {
      // A solver that throws must not take the thread (and std::terminate the node) with it.
      plan = PlanResult();
      plan.message = std::string("re-plan failed: ") + e.what();
    }
    l.lock();
    done_.emplace(Finished{std::move(job), std::move(plan)});
    cv_.notify_all();
  }
}

void AsyncPlanFollower::submit(ReplanQuery query, const Tag& tag, double t) {
  cancel_ = false;  // nothing is in flight: no solve reads it now
  {
    std::lock_guard<std::mutex> l(mutex_);
    job_.emplace(Job{std::move(query), tag, t});
  }
  cv_.notify_all();
  in_flight_ = true;
  ++stats_.submitted;
}

void AsyncPlanFollower::waitForSolve() {
  if (!in_flight_) return;
  std::unique_lock<std::mutex> l(mutex_);
  cv_.wait(l, [&] { return done_.has_value(); });
}

void AsyncPlanFollower::consider(Finished f, const Tag& now, double t,
                                 const Eigen::Vector3d& pose) {
  if (!(f.job.tag == now)) {
    ++stats_.foreign;
    resolve_now_ = true;
    return;
  }
  if (stopped(f.plan.status)) {
    ++stats_.failed;  // the next solve comes with the period: a deadline is not retried at once
    return;
  }
  // The plan runs from the pose and time the solve started from; where it puts the box now is
  // compared with where the box is now.
  const std::optional<Eigen::Vector3d> predicted = predictedPose(f.plan.path, t - f.job.t0);
  if (!predicted ||
      ((*predicted).head<2>() - pose.head<2>()).norm() > params_.stale_position_tolerance ||
      std::abs(std::remainder((*predicted)(2) - pose(2), 2 * M_PI)) >
          params_.stale_angle_tolerance) {
    ++stats_.stale;
    resolve_now_ = true;
    return;
  }
  angles_ = std::move(f.plan.angles);
  final_time_ = f.plan.final_time;
  plan_t0_ = f.job.t0;
  plan_reached_ = f.plan.success;
  ++stats_.used;
}

PushDecision AsyncPlanFollower::step(const Body& body, const PlannerOptions& options,
                                     const Body* optimistic, double t,
                                     const Eigen::Vector3d& pose) {
  PushDecision d;
  d.at_goal = atGoal(pose, goal_, p_);
  d.inside_table = true;
  const Tag now{push_, goal_, body.canonicalDescription()};
  auto takeFinished = [&] {
    std::optional<Finished> f;
    {
      std::lock_guard<std::mutex> l(mutex_);
      f.swap(done_);
    }
    if (f) {
      in_flight_ = false;
      consider(std::move(*f), now, t, pose);
    }
  };
  if (in_flight_) {
    if (params_.wait_for_solve) waitForSolve();  // one cancelled by reset() or setGoal()
    takeFinished();
  }
  if (!in_flight_ && (resolve_now_ || t - requested_at_ >= params_.replan_period - 1e-9)) {
    // Warm start: the plan being followed, from now on.
    std::vector<double> warm;
    if (plan_reached_) warm = shiftedWarmStart(angles_, final_time_, t - plan_t0_);
    submit(ReplanQuery{body, optimistic ? std::optional<Body>(*optimistic) : std::nullopt, options,
                       p_, pose, goal_, segments_, params_.allow_loops, std::move(warm),
                       params_.deadline, params_.loop_lead_in},
           now, t);
    requested_at_ = t;
    resolve_now_ = false;
    if (params_.wait_for_solve) {
      waitForSolve();
      takeFinished();
    }
  }
  d.phi = followedAngle(angles_, final_time_, t - plan_t0_, p_.task.max_angle);
  d.may_recross = params_.allow_loops && plan_reached_;
  d.replanned = true;
  return d;
}

void AsyncPlanFollower::newPush() {
  ++push_;
  if (in_flight_) cancel_ = true;
  angles_.clear();
  final_time_ = 0.0;
  plan_t0_ = 0.0;
  plan_reached_ = false;
  resolve_now_ = false;
  requested_at_ = -std::numeric_limits<double>::infinity();
}

void AsyncPlanFollower::setGoal(const Eigen::Vector3d& goal) {
  goal_ = goal;
  newPush();
}

void AsyncPlanFollower::reset() { newPush(); }

AsyncReplanningLaw::AsyncReplanningLaw(const PushPlanner& planner, const PushControllerParams& p,
                                       const Eigen::Vector3d& goal, int segments,
                                       const AsyncReplanParams& params, const FeedbackTable* table,
                                       ReplanSolver solver)
    : planner_(planner),
      p_(p),
      table_(table),
      table_law_(table ? std::make_unique<TableLaw>(*table, p, goal) : nullptr),
      follower_(p, goal, segments, params, std::move(solver)) {}

PushDecision AsyncReplanningLaw::decide(double t, const Eigen::Vector3d& box) {
  const PushDecision d = follower_.step(planner_.body(), planner_.options(), nullptr, t, box);
  if (!follower_.following() && table_law_) return table_law_->decide(t, box);
  return d;
}

void AsyncReplanningLaw::reset() {
  if (table_law_) table_law_->reset();
  follower_.reset();
}

void AsyncReplanningLaw::setGoal(const Eigen::Vector3d& goal) {
  if (table_) table_law_ = std::make_unique<TableLaw>(*table_, p_, goal);
  follower_.setGoal(goal);
}

}  // namespace point_push
