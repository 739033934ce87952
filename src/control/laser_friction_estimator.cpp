#include "point_push/control/laser_friction_estimator.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "point_push/control/friction_estimator.h"
#include "point_push/mechanics/point_contact_model.h"
#include "point_push/mechanics/steady_state.h"

namespace point_push {

namespace {
constexpr double kHuber = 1.5;  // Huber's k in robust sigmas (95 % efficiency under Gaussian noise)
constexpr double kMadToSigma = 1.4826;  // MAD of a Gaussian to its sigma

double median(std::vector<double> v) {
  const size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + m, v.end());
  if (v.size() % 2) return v[m];
  return 0.5 * (v[m] + *std::max_element(v.begin(), v.begin() + m));
}

// Robust sigma of r about its median (1.4826 MAD), at least `floor`.
double robustScale(const std::vector<double>& r, double floor) {
  const double m = median(r);
  std::vector<double> dev(r.size());
  for (size_t k = 0; k < r.size(); ++k) dev[k] = std::abs(r[k] - m);
  return std::max(kMadToSigma * median(dev), floor);
}

// Huber cost of r about its Huber M-estimate of location (threshold h), found by IRLS from the
// median.
double huberCost(const std::vector<double>& r, double h) {
  double a = median(r);
  for (int it = 0; it < 10; ++it) {
    double sw = 0.0, swr = 0.0;
    for (double x : r) {
      const double w = std::min(1.0, h / std::max(std::abs(x - a), 1e-300));
      sw += w, swr += w * x;
    }
    a = swr / sw;
  }
  double sum = 0.0;
  for (double x : r) {
    const double u = std::abs(x - a);
    sum += u <= h ? 0.5 * u * u : h * u - 0.5 * h * h;
  }
  return sum;
}
}  // namespace

std::string LaserFrictionEstimatorParams::validate() const {
  if (!(window >= 0.2) || !std::isfinite(window)) return "window: must be >= 0.2 s";
  if (min_poses < 4) return "min_poses: must be >= 4";
  if (!(max_excess > 0.0) || !std::isfinite(max_excess)) return "max_excess: must be > 0";
  if (!(excess_step > 0.0) || !(excess_step <= max_excess))
    return "excess_step: must be in (0, max_excess]";
  if (!(max_angle > 0.0) || !(max_angle < 1.5)) return "max_angle: must be in (0, 1.5) rad";
  if (angle_points < 3) return "angle_points: must be >= 3";
  if (!(heading_sigma > 0.0) || !std::isfinite(heading_sigma))
    return "heading_sigma: must be > 0 [rad]";
  if (!(correlation >= 1.0) || !std::isfinite(correlation)) return "correlation: must be >= 1";
  return "";
}

LaserFrictionEstimator::LaserFrictionEstimator(const Body& body, double speed,
                                               const LaserFrictionEstimatorParams& params)
    : params_(params) {
  if (const std::string bad = params.validate(); !bad.empty())
    throw ControlError("laser friction estimator: " + bad);
  if (!(speed > 0.0) || !std::isfinite(speed))
    throw ControlError("laser friction estimator: speed must be > 0 [m/s]");
  // Evenly spaced nodes from -max_excess to max_excess, no further apart than excess_step.
  const int half = static_cast<int>(std::ceil(params.max_excess / params.excess_step - 1e-9));
  step_ = params.max_excess / half;
  for (int j = -half; j <= half; ++j) excess_nodes_.push_back(j * step_);
  const size_t nc = excess_nodes_.size();
  table_.resize(params.angle_points * nc);
  for (size_t j = 0; j < nc; ++j) {
    const PointContactModel model(withSideFriction(body, excess_nodes_[j]));
    for (int i = 0; i < params.angle_points; ++i) {
      const double phi = -params.max_angle + 2.0 * params.max_angle * i / (params.angle_points - 1);
      try {
        table_[i * nc + j] = dynamicSteadyOmega(model, speed, phi);
      } catch (const NoSteadyStateError& e) {
        throw ControlError(std::string("laser friction estimator: ") + e.what());
      }
    }
  }
}

void LaserFrictionEstimator::reset() {
  commands_.clear();
  poses_.clear();
  estimate_ = FrictionEstimate();
}

double LaserFrictionEstimator::rate(double phi, int j) const {
  const int n = params_.angle_points;
  const double u =
      std::clamp((phi + params_.max_angle) / (2.0 * params_.max_angle) * (n - 1), 0.0, n - 1.0);
  const int i = std::min(static_cast<int>(u), n - 2);
  const double w = u - i;
  const size_t nc = excess_nodes_.size();
  return (1.0 - w) * table_[i * nc + j] + w * table_[(i + 1) * nc + j];
}

void LaserFrictionEstimator::command(double t, double phi) {
  if (!std::isfinite(t) || !std::isfinite(phi))
    throw ControlError("laser friction estimator: a command is not finite");
  if (!commands_.empty() && t < commands_.back().first)
    throw ControlError("laser friction estimator: command times must not decrease");
  if (!commands_.empty() && t == commands_.back().first)
    commands_.back().second = phi;
  else
    commands_.emplace_back(t, phi);
  // The turns of the poses already in are stored: only the command in force at the newest pose
  // and the later ones are needed (without a pose, a window's worth for a pose that comes late).
  const double keep = poses_.empty() ? t - params_.window : poses_.back().t;
  while (commands_.size() > 1 && commands_[1].first <= keep) commands_.pop_front();
}

bool LaserFrictionEstimator::measure(double t, const Eigen::Vector3d& pose) {
  if (!std::isfinite(t) || !pose.allFinite())
    throw ControlError("laser friction estimator: a pose is not finite");
  if (!poses_.empty() && !(t > poses_.back().t))
    throw ControlError("laser friction estimator: pose times must increase");
  if (commands_.empty() || t < commands_.front().first) return false;  // before the push
  const size_t nc = excess_nodes_.size();
  Pose p{t, pose(2), std::vector<double>(nc, 0.0)};
  if (!poses_.empty()) {
    // A tracker knows a symmetric footprint's heading only modulo its symmetry (pi/2 for a square,
    // pi otherwise), and a new track may start on another branch; the box itself turns far less
    // than pi/4 between scans, so the branch nearest the previous heading is the box's.
    const double quarter = 0.5 * M_PI;
    p.theta -= quarter * std::round((p.theta - poses_.back().theta) / quarter);
    // The heading turn from the previous pose, command piece by command piece (each angle held
    // from its time to the next command's).
    const double t0 = poses_.back().t;
    for (size_t i = 0; i < commands_.size(); ++i) {
      const double a = std::max(t0, commands_[i].first);
      const double b = std::min(t, i + 1 < commands_.size() ? commands_[i + 1].first : t);
      if (b <= a) continue;
      for (size_t j = 0; j < nc; ++j)
        p.turn[j] += (b - a) * rate(commands_[i].second, static_cast<int>(j));
    }
  }
  poses_.push_back(std::move(p));
  while (poses_.front().t < t - params_.window - 1e-9) poses_.pop_front();
  while (commands_.size() > 1 && commands_[1].first <= t) commands_.pop_front();
  if (static_cast<int>(poses_.size()) < params_.min_poses) return false;
  fit();
  return true;
}

void LaserFrictionEstimator::fit() {
  const size_t n = poses_.size(), nc = excess_nodes_.size();
  // Theta_k(c_j): the model's turn since the window's first pose.
  std::vector<double> cum(n * nc, 0.0);
  for (size_t k = 1; k < n; ++k)
    for (size_t j = 0; j < nc; ++j) cum[k * nc + j] = cum[(k - 1) * nc + j] + poses_[k].turn[j];
  auto residuals = [&](double c, std::vector<double>& r) {
    const double u = std::clamp((c - excess_nodes_.front()) / step_, 0.0, nc - 1.0);
    const size_t j = std::min(static_cast<size_t>(u), nc - 2);
    const double w = u - j;
    r.resize(n);
    for (size_t k = 0; k < n; ++k)
      r[k] = poses_[k].theta - ((1.0 - w) * cum[k * nc + j] + w * cum[k * nc + j + 1]);
  };
  // The Huber cost on each grid node, at one scale for all (costs at different scales do not
  // compare): the robust scale of the residuals at the node with the least absolute deviation.
  std::vector<double> r;
  double best_l1 = std::numeric_limits<double>::infinity();
  size_t l1_node = 0;
  for (size_t j = 0; j < nc; ++j) {
    residuals(excess_nodes_[j], r);
    const double m = median(r);
    double l1 = 0.0;
    for (double x : r) l1 += std::abs(x - m);
    if (l1 < best_l1) best_l1 = l1, l1_node = j;
  }
  residuals(excess_nodes_[l1_node], r);
  const double h = kHuber * robustScale(r, params_.heading_sigma);
  auto cost = [&](double c) {
    residuals(c, r);
    return huberCost(r, h);
  };
  std::vector<double> costs(nc);
  size_t best = 0;
  for (size_t j = 0; j < nc; ++j) {
    costs[j] = cost(excess_nodes_[j]);
    if (costs[j] < costs[best]) best = j;
  }
  double c = excess_nodes_[best];
  if (best > 0 &&
      best + 1 < nc) {  // the parabola's vertex through the best node and its neighbours
    const double f0 = costs[best - 1], f1 = costs[best], f2 = costs[best + 1];
    const double den = f0 - 2.0 * f1 + f2;
    if (den > 0.0) c += std::clamp(0.5 * (f0 - f2) / den, -0.5, 0.5) * step_;
  }
  // Its standard error: residual scale at c over the root of the centred sensitivity's sum of
  // squares (the offset is fitted too), inflated for the correlated errors.
  residuals(c, r);
  const double s = robustScale(r, params_.heading_sigma);
  const double u = std::clamp((c - excess_nodes_.front()) / step_, 0.0, nc - 1.0);
  const size_t j = std::min(static_cast<size_t>(u), nc - 2);
  double mean = 0.0, ss = 0.0;
  std::vector<double> sens(n);
  for (size_t k = 0; k < n; ++k)
    mean += (sens[k] = (cum[k * nc + j + 1] - cum[k * nc + j]) / step_);
  mean /= static_cast<double>(n);
  for (double x : sens) ss += (x - mean) * (x - mean);
  FrictionEstimate e;
  e.valid = true;
  e.excess = c;
  e.residual = s;
  e.sigma =
      ss > 0.0 ? s * std::sqrt(params_.correlation / ss) : std::numeric_limits<double>::infinity();
  e.confidence = std::isfinite(e.sigma) && e.sigma > 0.0 ? std::abs(c) / e.sigma : 0.0;
  e.poses = static_cast<int>(n);
  e.time = poses_.back().t;
  estimate_ = e;
}

std::string FrictionGateParams::validate() const {
  if (!(dead_band >= 0.0) || !std::isfinite(dead_band)) return "dead_band: must be >= 0";
  if (!(min_confidence >= 0.0) || !std::isfinite(min_confidence))
    return "min_confidence: must be >= 0";
  if (confirmations < 1) return "confirmations: must be >= 1";
  return "";
}

FrictionGate::FrictionGate(const FrictionGateParams& params)
    : params_(params), opened_at_(std::nan("")) {
  if (const std::string bad = params.validate(); !bad.empty())
    throw ControlError("friction gate: " + bad);
}

void FrictionGate::reset() {
  streak_ = 0;
  streak_sign_ = 0;
  open_ = false;
  side_ = 0;
  opened_at_ = std::nan("");
}

bool FrictionGate::update(const FrictionEstimate& e) {
  if (open_ || !e.valid) return open_;
  const int sign = e.excess > 0.0 ? 1 : -1;
  if (std::abs(e.excess) >= params_.dead_band && e.confidence >= params_.min_confidence) {
    streak_ = sign == streak_sign_ ? streak_ + 1 : 1;
    streak_sign_ = sign;
  } else {
    streak_ = 0;
    streak_sign_ = 0;
  }
  if (streak_ >= params_.confirmations) {
    open_ = true;
    side_ = sign;
    opened_at_ = e.time;
  }
  return open_;
}

}  // namespace point_push
