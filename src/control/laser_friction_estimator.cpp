#include "point_push/control/laser_friction_estimator.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "point_push/control/friction_estimator.h"
#include "point_push/mechanics/point_contact_model.h"
#include "point_push/mechanics/steady_state.h"
#include "point_push/util/statistics.h"

namespace point_push {

namespace {
constexpr double kHuber = 1.5;  // Huber's k in robust sigmas (95 % efficiency under Gaussian noise)
constexpr double kMadToSigma = 1.4826;  // MAD of a Gaussian to its sigma

// Evenly spaced nodes from -max to max, no further apart than `step`; their spacing in *spacing.
std::vector<double> symmetricNodes(double max, double step, double* spacing) {
  const int half = static_cast<int>(std::ceil(max / step - 1e-9));
  *spacing = max / half;
  std::vector<double> nodes;
  for (int k = -half; k <= half; ++k) nodes.push_back(k * *spacing);
  return nodes;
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
  if (!(max_spread >= 0.0 && max_spread <= 0.8)) return "max_spread: must be in [0, 0.8]";
  if (max_spread > 0.0) {
    if (!(spread_step > 0.0) || !(spread_step <= max_spread))
      return "spread_step: must be in (0, max_spread]";
    if (!(spread_window >= window) || !std::isfinite(spread_window))
      return "spread_window: must be >= window";
    if (!(spread_period > 0.0) || !std::isfinite(spread_period))
      return "spread_period: must be > 0 [s]";
    if (!(spread_prior > 0.0) || !std::isfinite(spread_prior)) return "spread_prior: must be > 0";
  }
  if (!(max_offset >= 0.0 && max_offset <= 0.15)) return "max_offset: must be in [0, 0.15] m";
  if (max_offset > 0.0) {
    if (max_spread > 0.0) return "max_offset: not with max_spread";
    if (!(offset_step > 0.0) || !(offset_step <= max_offset))
      return "offset_step: must be in (0, max_offset]";
  }
  return "";
}

LaserFrictionEstimator::LaserFrictionEstimator(const Body& body, double speed,
                                               const LaserFrictionEstimatorParams& params)
    : params_(params) {
  if (const std::string bad = params.validate(); !bad.empty())
    throw ControlError("laser friction estimator: " + bad);
  if (!(speed > 0.0) || !std::isfinite(speed))
    throw ControlError("laser friction estimator: speed must be > 0 [m/s]");
  excess_nodes_ = symmetricNodes(params.max_excess, params.excess_step, &step_);
  offset_mode_ = params.max_offset > 0.0;
  if (offset_mode_)
    spread_nodes_ = symmetricNodes(params.max_offset, params.offset_step, &spread_step_);
  else if (params.max_spread > 0.0)
    spread_nodes_ = symmetricNodes(params.max_spread, params.spread_step, &spread_step_);
  else
    spread_nodes_ = {0.0};
  const size_t nc = excess_nodes_.size(), ns = spread_nodes_.size(), nodes = nc * ns;
  table_.resize(params.angle_points * nodes);
  for (size_t k = 0; k < ns; ++k) {
    const Body spread = offset_mode_ ? withContactOffset(body, spread_nodes_[k])
                                     : withSupportSpread(body, spread_nodes_[k]);
    for (size_t j = 0; j < nc; ++j) {
      const PointContactModel model(withSideFriction(spread, excess_nodes_[j]));
      for (int i = 0; i < params.angle_points; ++i) {
        const double phi =
            -params.max_angle + 2.0 * params.max_angle * i / (params.angle_points - 1);
        try {
          table_[i * nodes + j * ns + k] = dynamicSteadyOmega(model, speed, phi);
        } catch (const NoSteadyStateError& e) {
          throw ControlError(std::string("laser friction estimator: ") + e.what());
        }
      }
    }
  }
}

void LaserFrictionEstimator::reset() {
  commands_.clear();
  poses_.clear();
  estimate_ = FrictionEstimate();
  spread_ = spread_fit_ = 0.0;
  spread_sigma_ = std::numeric_limits<double>::infinity();
  last_spread_fit_ = -std::numeric_limits<double>::infinity();
}

double LaserFrictionEstimator::rate(double phi, size_t node) const {
  const int n = params_.angle_points;
  const double u =
      std::clamp((phi + params_.max_angle) / (2.0 * params_.max_angle) * (n - 1), 0.0, n - 1.0);
  const int i = std::min(static_cast<int>(u), n - 2);
  const double w = u - i;
  const size_t nodes = excess_nodes_.size() * spread_nodes_.size();
  return (1.0 - w) * table_[i * nodes + node] + w * table_[(i + 1) * nodes + node];
}

void LaserFrictionEstimator::command(double t, double phi, double offset) {
  if (!std::isfinite(t) || !std::isfinite(phi) || !std::isfinite(offset))
    throw ControlError("laser friction estimator: a command is not finite");
  if (!commands_.empty() && t < commands_.back().t)
    throw ControlError("laser friction estimator: command times must not decrease");
  if (!commands_.empty() && t == commands_.back().t)
    commands_.back().phi = phi, commands_.back().offset = offset;
  else
    commands_.push_back({t, phi, offset});
  // The turns of the poses already in are stored: only the command in force at the newest pose
  // and the later ones are needed (without a pose, a window's worth for a pose that comes late).
  const double keep = poses_.empty() ? t - params_.window : poses_.back().t;
  while (commands_.size() > 1 && commands_[1].t <= keep) commands_.pop_front();
}

bool LaserFrictionEstimator::measure(double t, const Eigen::Vector3d& pose) {
  if (!std::isfinite(t) || !pose.allFinite())
    throw ControlError("laser friction estimator: a pose is not finite");
  if (!poses_.empty() && !(t > poses_.back().t))
    throw ControlError("laser friction estimator: pose times must increase");
  if (commands_.empty() || t < commands_.front().t) return false;  // before the push
  const size_t nc = excess_nodes_.size(), ns = spread_nodes_.size();
  const size_t nodes = offset_mode_ ? nc : nc * ns;
  Pose p{t, pose(2), std::vector<double>(nodes, 0.0)};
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
      const double a = std::max(t0, commands_[i].t);
      const double b = std::min(t, i + 1 < commands_.size() ? commands_[i + 1].t : t);
      if (b <= a) continue;
      if (offset_mode_) {  // at the command's offset, linear between the offset nodes
        const double u =
            std::clamp((commands_[i].offset - spread_nodes_.front()) / spread_step_, 0.0, ns - 1.0);
        const size_t k = std::min(static_cast<size_t>(u), ns - 2);
        const double w = u - k;
        for (size_t j = 0; j < nc; ++j)
          p.turn[j] += (b - a) * ((1.0 - w) * rate(commands_[i].phi, j * ns + k) +
                                  w * rate(commands_[i].phi, j * ns + k + 1));
      } else {
        for (size_t j = 0; j < nodes; ++j) p.turn[j] += (b - a) * rate(commands_[i].phi, j);
      }
    }
  }
  poses_.push_back(std::move(p));
  const bool two = !offset_mode_ && spread_nodes_.size() > 1;
  const double kept = two ? params_.spread_window : params_.window;
  while (poses_.front().t < t - kept - 1e-9) poses_.pop_front();
  while (commands_.size() > 1 && commands_[1].t <= t) commands_.pop_front();
  size_t first = 0;  // the short window's first pose
  while (poses_[first].t < t - params_.window - 1e-9) ++first;
  if (static_cast<int>(poses_.size() - first) < params_.min_poses) return false;
  if (two && t - last_spread_fit_ >= params_.spread_period - 1e-9) {
    fitSpread();
    last_spread_fit_ = t;
  }
  fit(first);
  return true;
}

// The joint fit of (c, s) over every pose kept (spread_window): the Huber cost on the grid of
// both, refined by a parabola along each axis through the best node, and the standard error of
// s from the 2 x 2 information of the centred sensitivities (c fitted too).
void LaserFrictionEstimator::fitSpread() {
  const size_t n = poses_.size(), nc = excess_nodes_.size(), ns = spread_nodes_.size(),
               nodes = nc * ns;
  std::vector<double> cum(n * nodes, 0.0);
  for (size_t k = 1; k < n; ++k)
    for (size_t j = 0; j < nodes; ++j)
      cum[k * nodes + j] = cum[(k - 1) * nodes + j] + poses_[k].turn[j];
  // Residuals at (c, s), bilinear in the grid.
  auto cell = [](double v, double lo, double step, size_t count, size_t& i, double& w) {
    const double u = std::clamp((v - lo) / step, 0.0, count - 1.0);
    i = std::min(static_cast<size_t>(u), count - 2);
    w = u - i;
  };
  std::vector<double> r(n);
  auto residuals = [&](double c, double sp) {
    size_t j, k;
    double wc, ws;
    cell(c, excess_nodes_.front(), step_, nc, j, wc);
    cell(sp, spread_nodes_.front(), spread_step_, ns, k, ws);
    for (size_t q = 0; q < n; ++q) {
      const double* row = &cum[q * nodes];
      const double lo = (1.0 - wc) * row[j * ns + k] + wc * row[(j + 1) * ns + k];
      const double hi = (1.0 - wc) * row[j * ns + k + 1] + wc * row[(j + 1) * ns + k + 1];
      r[q] = poses_[q].theta - ((1.0 - ws) * lo + ws * hi);
    }
  };
  double best_l1 = std::numeric_limits<double>::infinity();
  size_t l1_node = 0;
  for (size_t node = 0; node < nodes; ++node) {
    for (size_t q = 0; q < n; ++q) r[q] = poses_[q].theta - cum[q * nodes + node];
    const double m = median(r);
    double l1 = 0.0;
    for (double x : r) l1 += std::abs(x - m);
    if (l1 < best_l1) best_l1 = l1, l1_node = node;
  }
  for (size_t q = 0; q < n; ++q) r[q] = poses_[q].theta - cum[q * nodes + l1_node];
  const double h = kHuber * robustScale(r, params_.heading_sigma);
  std::vector<double> costs(nodes);
  size_t best = 0;
  for (size_t node = 0; node < nodes; ++node) {
    for (size_t q = 0; q < n; ++q) r[q] = poses_[q].theta - cum[q * nodes + node];
    costs[node] = huberCost(r, h);
    if (costs[node] < costs[best]) best = node;
  }
  const size_t bj = best / ns, bk = best % ns;
  double c = excess_nodes_[bj], sp = spread_nodes_[bk];
  auto vertex = [](double f0, double f1, double f2) {
    const double den = f0 - 2.0 * f1 + f2;
    return den > 0.0 ? std::clamp(0.5 * (f0 - f2) / den, -0.5, 0.5) : 0.0;
  };
  if (bj > 0 && bj + 1 < nc) c += vertex(costs[best - ns], costs[best], costs[best + ns]) * step_;
  if (bk > 0 && bk + 1 < ns)
    sp += vertex(costs[best - 1], costs[best], costs[best + 1]) * spread_step_;
  residuals(c, sp);
  const double scale = robustScale(r, params_.heading_sigma);
  // Sensitivities to c and s at the best node (one grid step, inside the grid).
  const size_t jc = std::min(bj, nc - 2), ks = std::min(bk, ns - 2);
  std::vector<double> dc(n), ds(n);
  double mc = 0.0, ms = 0.0;
  for (size_t q = 0; q < n; ++q) {
    const double* row = &cum[q * nodes];
    mc += (dc[q] = (row[(jc + 1) * ns + bk] - row[jc * ns + bk]) / step_);
    ms += (ds[q] = (row[bj * ns + ks + 1] - row[bj * ns + ks]) / spread_step_);
  }
  mc /= static_cast<double>(n), ms /= static_cast<double>(n);
  double scc = 0.0, sss = 0.0, scs = 0.0;
  for (size_t q = 0; q < n; ++q) {
    scc += (dc[q] - mc) * (dc[q] - mc);
    sss += (ds[q] - ms) * (ds[q] - ms);
    scs += (dc[q] - mc) * (ds[q] - ms);
  }
  const double det = scc * sss - scs * scs;
  spread_fit_ = sp;
  spread_sigma_ = det > 1e-12 * std::max(scc * sss, 1e-300)
                      ? scale * std::sqrt(params_.correlation * scc / det)
                      : std::numeric_limits<double>::infinity();
  const double p2 = params_.spread_prior * params_.spread_prior;
  spread_ = std::isfinite(spread_sigma_) ? sp * p2 / (p2 + spread_sigma_ * spread_sigma_) : 0.0;
}

void LaserFrictionEstimator::fit(size_t first) {
  const size_t n = poses_.size() - first, nc = excess_nodes_.size(),
               ns = offset_mode_ ? 1 : spread_nodes_.size();
  // The turn of each c node on the body with the spread in use (linear in s between its nodes).
  size_t ks = 0;
  double ws = 0.0;
  if (ns > 1) {
    const double u = std::clamp((spread_ - spread_nodes_.front()) / spread_step_, 0.0, ns - 1.0);
    ks = std::min(static_cast<size_t>(u), ns - 2);
    ws = u - ks;
  }
  auto turn = [&](const Pose& p, size_t j) {
    return ns == 1 ? p.turn[j] : (1.0 - ws) * p.turn[j * ns + ks] + ws * p.turn[j * ns + ks + 1];
  };
  // Theta_k(c_j): the model's turn since the window's first pose.
  std::vector<double> cum(n * nc, 0.0);
  for (size_t k = 1; k < n; ++k)
    for (size_t j = 0; j < nc; ++j)
      cum[k * nc + j] = cum[(k - 1) * nc + j] + turn(poses_[first + k], j);
  auto residuals = [&](double c, std::vector<double>& r) {
    const double u = std::clamp((c - excess_nodes_.front()) / step_, 0.0, nc - 1.0);
    const size_t j = std::min(static_cast<size_t>(u), nc - 2);
    const double w = u - j;
    r.resize(n);
    for (size_t k = 0; k < n; ++k)
      r[k] = poses_[first + k].theta - ((1.0 - w) * cum[k * nc + j] + w * cum[k * nc + j + 1]);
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
  e.spread = spread_;
  e.spread_fit = spread_fit_;
  e.spread_sigma = spread_sigma_;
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
