#include "point_push/control/adaptive_law.h"

#include <cmath>

namespace point_push {

std::string AdaptiveLawParams::validate() const {
  if (!(replan_period > 0.0) || !std::isfinite(replan_period)) return "replan_period: must be > 0 [s]";
  if (!(dead_band >= 0.0) || !std::isfinite(dead_band)) return "dead_band: must be >= 0";
  return estimator.validate();
}

namespace {

AdaptiveLawParams checked(const AdaptiveLawParams& a, const PushControllerParams& p, int segments) {
  if (segments < 1) throw ControlError("adaptive law: needs segments >= 1");
  if (const std::string bad = a.validate(); !bad.empty()) throw ControlError("adaptive law: " + bad);
  if (const std::string bad = p.task.validate(); !bad.empty()) throw ControlError("adaptive law: " + bad);
  return a;
}

}  // namespace

AdaptiveLaw::AdaptiveLaw(const PushPlanner& planner, const PushControllerParams& p, const Eigen::Vector3d& goal,
                         int segments, const AdaptiveLawParams& params, const FeedbackTable* table)
    : planner_(planner),
      params_(checked(params, p, segments)),
      table_law_(table ? std::make_unique<TableLaw>(*table, p, goal) : nullptr),
      follower_(p, goal, segments, params_.replan_period, params_.allow_loops),
      estimator_(planner.body(), p.task, params_.estimator),
      replanning_(table == nullptr),
      body_(planner.body()) {}

void AdaptiveLaw::reset() {
  if (table_law_) table_law_->reset();
  follower_.reset();
  estimator_.reset();
  replanning_ = table_law_ == nullptr;
  last_phi_ = 0.0;
  excess_ = 0.0;
  body_ = planner_.body();
}

PushDecision AdaptiveLaw::decide(double t, const Eigen::Vector3d& box) {
  estimator_.add(t, box, last_phi_);
  const double c = std::abs(estimator_.estimate()) < params_.dead_band ? 0.0 : estimator_.estimate();
  if (c != 0.0) replanning_ = true;
  PushDecision d;
  if (!replanning_) {
    d = table_law_->decide(t, box);
  } else {
    if (c != excess_) {
      excess_ = c;
      body_ = withSideFriction(planner_.body(), c);
    }
    d = follower_.step(body_, planner_.options(), c != 0.0 ? &planner_.body() : nullptr, t, box);
  }
  last_phi_ = d.phi;
  return d;
}

}  // namespace point_push
