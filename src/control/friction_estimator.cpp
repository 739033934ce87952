#include "point_push/control/friction_estimator.h"

#include <cmath>
#include <limits>
#include <optional>

#include "point_push/mechanics/integrators.h"
#include "point_push/mechanics/point_contact_model.h"

namespace point_push {

Body withSideFriction(const Body& body, double c) {
  if (!std::isfinite(c)) throw ControlError("side friction: the excess must be finite");
  std::vector<SupportSpec> s = body.supportSpecs();
  for (auto& sp : s) {  // body frame: y is measured from the centre of mass
    if (c > 0.0 && sp.position.y() > 0.0) sp.mu *= 1.0 + c;
    if (c < 0.0 && sp.position.y() < 0.0) sp.mu *= 1.0 - c;
  }
  return body.withSupports(s);
}

Body withSupportSpread(const Body& body, double s) {
  if (!std::isfinite(s) || !(s > -0.9))
    throw ControlError("support spread: s must be finite and > -0.9");
  if (s == 0.0) return body;
  std::vector<SupportSpec> specs = body.supportSpecs();
  for (auto& sp : specs) sp.position *= 1.0 + s;  // body frame: about the centre of mass
  return body.withSupports(specs);
}

Body withContactOffset(const Body& body, double offset) {
  if (!std::isfinite(offset)) throw ControlError("contact offset: must be finite");
  const std::optional<Eigen::Vector2d> n = body.contactFaceNormal();
  if (!n) throw ControlError("contact offset: the contact is at a corner, on no one face");
  return body.withContact(body.contact() + offset * Eigen::Vector2d(-n->y(), n->x()));
}

std::string SideFrictionEstimatorParams::validate() const {
  if (!(window >= 0.1) || !std::isfinite(window)) return "window: must be >= 0.1 s";
  if (!(max_excess > 0.0) || !std::isfinite(max_excess)) return "max_excess: must be > 0";
  return "";
}

SideFrictionEstimator::SideFrictionEstimator(const Body& body, const PushTask& task,
                                             const SideFrictionEstimatorParams& params)
    : body_(body), speed_(task.speed), params_(params) {
  if (!(speed_ > 0.0) || !std::isfinite(speed_))
    throw ControlError("friction estimator: speed: must be > 0 [m/s]");
  if (const std::string bad = params.validate(); !bad.empty())
    throw ControlError("friction estimator: " + bad);
}

void SideFrictionEstimator::reset() {
  samples_.clear();
  estimate_ = 0.0;
  residual_ = 0.0;
}

namespace {
constexpr double kLever = 0.15;  // [m/rad] heading weight: the default box's contact lever arm
constexpr double kMaxStep =
    0.01;  // [s] RK4 step of the fit's runs (the omega transient takes ~0.02 s)
}  // namespace

// Sum of squared pose errors of the model with excess c, run from sample 1 (its rate: the
// heading change from sample 0) with the applied angles, against samples 2..n.
double SideFrictionEstimator::cost(double c) const {
  const PointContactModel model(withSideFriction(body_, c));
  const Sample& a = samples_[0];
  const Sample& b = samples_[1];
  const double omega = std::remainder(b.pose(2) - a.pose(2), 2 * M_PI) / (b.t - a.t);
  PushState s(b.pose(0), b.pose(1), b.pose(2), omega);
  double sum = 0.0;
  for (size_t k = 1; k + 1 < samples_.size(); ++k) {
    const double dt = samples_[k + 1].t - samples_[k].t;
    const int steps = std::max(1, static_cast<int>(std::ceil(dt / kMaxStep)));
    const double h = dt / steps, phi = samples_[k + 1].phi;
    auto f = [&](double, const PushState& y) { return model.derivative(y, speed_, phi); };
    for (int i = 0; i < steps; ++i) s = rk4Step(f, samples_[k].t + i * h, s, h);
    const Eigen::Vector3d& m = samples_[k + 1].pose;
    sum += (s.head<2>() - m.head<2>()).squaredNorm() +
           std::pow(kLever * std::remainder(s(2) - m(2), 2 * M_PI), 2);
  }
  return sum;
}

bool SideFrictionEstimator::add(double t, const Eigen::Vector3d& pose, double phi) {
  if (!std::isfinite(t) || !pose.allFinite() || !std::isfinite(phi))
    throw ControlError("friction estimator: a measurement is not finite");
  if (!samples_.empty() && !(t > samples_.back().t))
    throw ControlError("friction estimator: times must increase");
  samples_.push_back({t, pose, phi});
  // Keep the window and the one sample before it that the first rate needs.
  while (samples_.size() > 3 && samples_[1].t < t - params_.window - 1e-9) samples_.pop_front();
  if (samples_.size() < 4 || samples_[1].t > t - params_.window + 1e-9) return false;
  // A coarse grid, then golden section around its best point.
  constexpr int kGrid = 12;
  const double step = 2.0 * params_.max_excess / kGrid;
  double best_c = 0.0, best = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= kGrid; ++i) {
    const double c = -params_.max_excess + i * step;
    const double v = cost(c);
    if (v < best) best = v, best_c = c;
  }
  double lo = std::max(-params_.max_excess, best_c - step),
         hi = std::min(params_.max_excess, best_c + step);
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = hi - g * (hi - lo), x2 = lo + g * (hi - lo);
  double f1 = cost(x1), f2 = cost(x2);
  for (int i = 0; i < 20; ++i) {
    if (f1 < f2) {
      hi = x2, x2 = x1, f2 = f1, x1 = hi - g * (hi - lo), f1 = cost(x1);
    } else {
      lo = x1, x1 = x2, f1 = f2, x2 = lo + g * (hi - lo), f2 = cost(x2);
    }
  }
  const double c = f1 < f2 ? x1 : x2, v = std::min(f1, f2);
  if (v < best) best = v, best_c = c;
  estimate_ = best_c;
  residual_ = std::sqrt(best / static_cast<double>(samples_.size() - 2));
  return true;
}

}  // namespace point_push
