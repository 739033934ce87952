#include "point_push/control/adaptive_law.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace point_push {

std::string AdaptiveLawParams::validate() const {
  if (!(replan_period > 0.0) || !std::isfinite(replan_period))
    return "replan_period: must be > 0 [s]";
  if (!(dead_band >= 0.0) || !std::isfinite(dead_band)) return "dead_band: must be >= 0";
  if (!(loop_lead_in >= 0.0 && loop_lead_in <= 10.0)) return "loop_lead_in: must be in [0, 10] m";
  if (asynchronous && !(deadline > 0.0 && deadline <= 60.0))
    return "deadline: must be in (0, 60] s";
  if (check_direct && !(probe_time_limit > 0.0 && probe_time_limit <= 60.0))
    return "probe_time_limit: must be in (0, 60] s";
  if (const std::string bad = laser_estimator.validate(); laser_poses && !bad.empty())
    return "laser_estimator." + bad;
  if (const std::string bad = gate.validate(); laser_poses && !bad.empty()) return "gate." + bad;
  if (contact_offset && !(laser_poses && laser_estimator.max_offset > 0.0))
    return "contact_offset: needs laser_poses and laser_estimator.max_offset > 0";
  if (contact_offset && !(offset_filter > 0.0 && offset_filter <= 60.0))
    return "offset_filter: must be in (0, 60] s";
  return estimator.validate();
}

namespace {

AdaptiveLawParams checked(const AdaptiveLawParams& a, const PushControllerParams& p, int segments) {
  if (segments < 1) throw ControlError("adaptive law: needs segments >= 1");
  if (const std::string bad = a.validate(); !bad.empty())
    throw ControlError("adaptive law: " + bad);
  if (const std::string bad = p.task.validate(); !bad.empty())
    throw ControlError("adaptive law: " + bad);
  return a;
}

AsyncReplanParams asyncParams(const AdaptiveLawParams& a) {
  AsyncReplanParams r;
  r.replan_period = a.replan_period;
  r.allow_loops = a.allow_loops;
  r.deadline = a.deadline;
  r.loop_lead_in = a.loop_lead_in;
  return r;
}

}  // namespace

AdaptiveLaw::AdaptiveLaw(const PushPlanner& planner, const PushControllerParams& p,
                         const Eigen::Vector3d& goal, int segments, const AdaptiveLawParams& params,
                         const FeedbackTable* table)
    : planner_(planner),
      params_(checked(params, p, segments)),
      table_law_(table ? std::make_unique<TableLaw>(*table, p, goal) : nullptr),
      follower_(p, goal, segments, params_.replan_period, params_.allow_loops,
                params_.loop_lead_in),
      async_(params_.asynchronous
                 ? std::make_unique<AsyncPlanFollower>(p, goal, segments, asyncParams(params_))
                 : nullptr),
      estimator_(planner.body(), p.task, params_.estimator),
      laser_(params_.laser_poses ? std::make_unique<LaserFrictionEstimator>(
                                       planner.body(), p.task.speed, params_.laser_estimator)
                                 : nullptr),
      gate_(params_.gate),
      replanning_(table == nullptr),
      body_(planner.body()),
      spread_body_(planner.body()),
      p_(p),
      goal_(goal) {}

AdaptiveLaw::~AdaptiveLaw() {
  if (probe_.valid()) {
    *probe_cancel_ = true;
    probe_.wait();
  }
}

void AdaptiveLaw::checkDirect(const Eigen::Vector3d& box) {
  auto reaches = [&](const PlanResult& r) {
    return r.success ||
           (r.status != PlanStatus::kInvalidRequest && r.status != PlanStatus::kCancelled &&
            r.status != PlanStatus::kDeadline && withinGoalTolerances(r.terminal_error, p_));
  };
  if (!probe_.valid()) {
    PlanRequest request;
    request.start = box;
    request.goal = goal_;
    request.task = p_.task;
    PlannerOptions options = planner_.options();
    if (!params_.asynchronous) {
      direct_checked_ = true;
      if (!reaches(PushPlanner(planner_.body(), options).plan(request))) replanning_ = true;
      return;
    }
    options.time_limit = params_.probe_time_limit;
    probe_cancel_ = std::make_shared<std::atomic<bool>>(false);
    probe_ = std::async(std::launch::async,
                        [body = planner_.body(), options, request, cancel = probe_cancel_] {
                          return PushPlanner(body, options).plan(request, cancel.get());
                        });
    return;
  }
  if (probe_.wait_for(std::chrono::seconds(0)) != std::future_status::ready) return;
  const PlanResult r = probe_.get();
  direct_checked_ = true;
  // A solve stopped by its time limit says nothing: the table law goes on.
  if (r.status != PlanStatus::kDeadline && !reaches(r)) replanning_ = true;
}

void AdaptiveLaw::reset() {
  if (table_law_) table_law_->reset();
  follower_.reset();
  if (async_) async_->reset();
  estimator_.reset();
  if (laser_) laser_->reset();  // keeps its rate table: it depends on the body and speed only
  if (probe_.valid()) {
    *probe_cancel_ = true;
    probe_.wait();
    probe_ = {};
  }
  direct_checked_ = false;
  gate_.reset();
  replanning_ = table_law_ == nullptr;
  last_phi_ = 0.0;
  excess_ = 0.0;
  spread_ = 0.0;
  measured_offset_ = offset_ = 0.0;
  offset_t_ = NAN;
  body_ = planner_.body();
  spread_body_ = planner_.body();
}

void AdaptiveLaw::resume() {
  if (table_law_) table_law_->reset();
  follower_.reset();
  if (async_) async_->reset();
  estimator_.reset();
  if (laser_) laser_->reset();
  if (probe_.valid()) {
    *probe_cancel_ = true;
    probe_.wait();
    probe_ = {};
  }
  direct_checked_ = false;
  last_phi_ = 0.0;
  offset_t_ = NAN;  // the tip is on the box again: the offset is measured afresh
}

void AdaptiveLaw::observe(double t, const Eigen::Vector3d& box) {
  if (!laser_) throw ControlError("adaptive law: observe() needs laser_poses");
  if (laser_->measure(t, box)) gate_.update(laser_->estimate());
}

AdaptiveLawStatus AdaptiveLaw::status() const {
  AdaptiveLawStatus s;
  s.estimate = estimate();
  if (laser_) s.spread = laser_->estimate().spread;
  if (laser_) s.sigma = laser_->estimate().sigma, s.confidence = laser_->estimate().confidence;
  s.disturbance_seen = laser_ ? gate_.open() : replanning_;
  s.replanning = replanning_;
  s.phase = replanning_ ? "replan" : "table";
  return s;
}

PushDecision AdaptiveLaw::decide(double t, const Eigen::Vector3d& box) {
  double c = 0.0, spread = 0.0;
  if (params_.contact_offset) {
    const double m = std::clamp(measured_offset_, -params_.laser_estimator.max_offset,
                                params_.laser_estimator.max_offset);
    const double a =
        std::isfinite(offset_t_) ? 1.0 - std::exp(-(t - offset_t_) / params_.offset_filter) : 1.0;
    offset_ += a * (m - offset_);
    offset_t_ = t;
    // The contact's offset takes the second parameter's place (to the mm: no body for noise).
    spread = 1e-3 * std::round(offset_ / 1e-3);
  }
  if (laser_) {
    // The support spread (laser_estimator.max_spread > 0) is the body's own, not a disturbance
    // that may end: it is used whenever the law re-plans, shrunk to ~0 until the fit can tell it.
    if (!params_.contact_offset) spread = laser_->estimate().spread;
    // Until the gate opens the estimate is noise as far as the law is concerned; after, the
    // newest fit (outside the dead band) is the body planned on.
    if (gate_.open()) {
      replanning_ = true;
      c = std::abs(laser_->estimate().excess) < params_.dead_band ? 0.0 : laser_->estimate().excess;
    }
  } else {
    estimator_.add(t, box, last_phi_);
    c = std::abs(estimator_.estimate()) < params_.dead_band ? 0.0 : estimator_.estimate();
    if (c != 0.0) replanning_ = true;
  }
  if (params_.check_direct && !replanning_ && !direct_checked_) checkDirect(box);
  // The table law cannot bring a box back that has crossed the goal line off the goal (the
  // supervisor lets it cross only for a law that may loop, and judges the crossing): with loops
  // the law re-plans from there.
  const bool crossed = poseInGoalFrame(box, goal_).x() >= 0.0;
  if (!replanning_ && params_.allow_loops && crossed) replanning_ = true;
  PushDecision d;
  if (!replanning_) {
    d = table_law_->decide(t, box);
  } else {
    // Asynchronously the body changes only between solves: a solve's answer is used only for the
    // body it was asked for, and the estimate moves with every scan.
    if ((c != excess_ || spread != spread_) && !(async_ && async_->solving())) {
      excess_ = c;
      if (spread != spread_)
        spread_body_ = params_.contact_offset ? withContactOffset(planner_.body(), spread)
                                              : withSupportSpread(planner_.body(), spread);
      spread_ = spread;
      body_ = withSideFriction(spread_body_, c);
    }
    // The disturbance may end any moment: the direct approach is also tried without it.
    const Body* optimistic = excess_ != 0.0 ? &spread_body_ : nullptr;
    if (!async_) {
      d = follower_.step(body_, planner_.options(), optimistic, t, box);
    } else {
      d = async_->step(body_, planner_.options(), optimistic, t, box);
      if (!async_->following()) d = table_law_ ? table_law_->decide(t, box) : PushDecision{};
    }
  }
  // With loops the law brings back whatever crosses the line (above), in either phase.
  d.may_recross = d.may_recross || params_.allow_loops;
  last_phi_ = d.phi;
  if (laser_) laser_->command(t, d.phi, params_.contact_offset ? offset_ : 0.0);
  return d;
}

}  // namespace point_push
