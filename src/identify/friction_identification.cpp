#include "point_push/identify/friction_identification.h"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <iterator>
#include <sstream>
#include <thread>

#include "point_push/mechanics/contact_dynamics.h"
#include "point_push/util/statistics.h"

namespace point_push {

// ---------------------------------------------------------------------------------------------
// PoseLog
// ---------------------------------------------------------------------------------------------

PoseLog::PoseLog(std::vector<double> t, std::vector<Eigen::Vector3d> pose)
    : t_(std::move(t)), pose_(std::move(pose)) {
  if (t_.size() != pose_.size()) throw PathError("pose log: times and poses differ in number");
  if (t_.size() < 2) throw PathError("pose log: at least 2 samples are needed");
  for (size_t i = 0; i < t_.size(); ++i) {
    if (!std::isfinite(t_[i]) || !pose_[i].allFinite())
      throw PathError("pose log: sample " + std::to_string(i) + " is not finite");
    if (i > 0 && !(t_[i] > t_[i - 1]))
      throw PathError("pose log: sample " + std::to_string(i) + " is out of time order");
    if (i > 0)  // unwrap: the heading changes by less than pi between samples
      pose_[i](2) = pose_[i - 1](2) + std::remainder(pose_[i](2) - pose_[i - 1](2), 2 * M_PI);
  }
}

PoseLog PoseLog::fromCsv(const std::string& path, PathLogReport* report) {
  TimedLog log = readTimedLog(path, {"x", "y", "theta"}, PusherPath::kHoldTime, report);
  std::vector<Eigen::Vector3d> pose;
  pose.reserve(log.values.size());
  for (const auto& v : log.values) pose.emplace_back(v(0), v(1), v(2));
  return PoseLog(std::move(log.t), std::move(pose));
}

Eigen::Vector3d PoseLog::at(double t) const {
  if (t <= t_.front()) return pose_.front();
  if (t >= t_.back()) return pose_.back();
  const size_t i = std::upper_bound(t_.begin(), t_.end(), t) - t_.begin();
  const double u = (t - t_[i - 1]) / (t_[i] - t_[i - 1]);
  return (1.0 - u) * pose_[i - 1] + u * pose_[i];
}

// ---------------------------------------------------------------------------------------------
// FrictionFamily
// ---------------------------------------------------------------------------------------------

FrictionFamily::FrictionFamily(const Body& nominal) : nominal_(nominal) {
  const auto& sup = nominal.supports();
  const int n = static_cast<int>(sup.size());
  const Eigen::Vector2d half = nominal.footprint() / 2, c = nominal.footprintCentre();
  double total = 0.0;
  for (const auto& s : sup) {
    load_.push_back(s.mu * s.normal_force);
    total += load_.back();
  }
  if (!(total > 0.0))
    throw BodyError("identify: the body's supports carry no friction (every mu is 0)");
  Eigen::VectorXd x(n), y(n);
  for (int i = 0; i < n; ++i) {
    x(i) = (sup[i].position.x() - c.x()) / half.x();
    y(i) = (sup[i].position.y() - c.y()) / half.y();
  }
  const std::vector<std::pair<std::string, Eigen::VectorXd>> terms = {
      {"a", x}, {"b", y}, {"c", x.cwiseProduct(y)}, {"d", x.cwiseAbs2() + y.cwiseAbs2()}};
  // Keep a term only if it adds a direction to the constant and the terms kept so far: one that
  // does not (d over four corners) changes no ratio between the supports.
  Eigen::MatrixXd kept = Eigen::MatrixXd::Ones(n, 1);
  for (const auto& [name, values] : terms) {
    Eigen::MatrixXd trial(n, kept.cols() + 1);
    trial << kept, values;
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(trial);
    qr.setThreshold(1e-9);
    if (qr.rank() == trial.cols()) {
      kept = trial;
      names_.push_back(name);
      basis_.push_back(values);
    }
  }
}

std::vector<double> FrictionFamily::weights(const double* shape) const {
  const size_t n = load_.size();
  std::vector<double> w(n);
  for (size_t i = 0; i < n; ++i) {
    double e = 0.0;
    for (size_t k = 0; k < basis_.size(); ++k) e += shape[k] * basis_[k](i);
    w[i] = load_[i] * std::exp(e);
  }
  return w;
}

Body FrictionFamily::apply(const double* shape) const {
  const std::vector<double> w = weights(shape);
  double total = 0.0, nominal_total = 0.0;
  for (size_t i = 0; i < w.size(); ++i) total += w[i], nominal_total += load_[i];
  std::vector<SupportSpec> specs = nominal_.supportSpecs();
  const auto& sup = nominal_.supports();
  for (size_t i = 0; i < specs.size(); ++i) {
    // The same normal loads (the body's own), the friction force reshaped, its total kept.
    const double force = w[i] * nominal_total / total;
    specs[i].mu = sup[i].normal_force > 0.0 ? force / sup[i].normal_force : specs[i].mu;
  }
  return nominal_.withSupports(specs);
}

Eigen::Vector2d FrictionFamily::frictionCentre(const double* shape) const {
  const std::vector<double> w = weights(shape);
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  double total = 0.0;
  for (size_t i = 0; i < w.size(); ++i)
    sum += w[i] * nominal_.supports()[i].position, total += w[i];
  return sum / total;
}

// ---------------------------------------------------------------------------------------------
// Windows
// ---------------------------------------------------------------------------------------------

std::string IdentifyParams::validate() const {
  auto positive = [](double v) { return v > 0.0 && std::isfinite(v); };
  if (!positive(window) || window > 60.0) return "window: must be > 0 and at most 60 s";
  if (!positive(sample_period) || sample_period > window)
    return "sample_period: must be > 0 and at most the window";
  if (!(pusher_radius >= 0.0 && pusher_radius <= 100.0)) return "pusher_radius: must be 0..100 m";
  if (!(contact_friction >= 0.0)) return "contact_friction: must be >= 0 (or inf)";
  if (fit_contact_friction && !(contact_friction > 0.0))
    return "contact_friction: the fit's start must be > 0";
  if (!(penetration_tolerance >= 0.0 && penetration_tolerance <= 0.1))
    return "penetration_tolerance: must be 0..0.1 m";
  if (!(contact_gap >= 0.0 && std::isfinite(contact_gap))) return "contact_gap: must be >= 0";
  if (!(min_motion >= 0.0 && std::isfinite(min_motion))) return "min_motion: must be >= 0";
  if (!(holdout >= 0.0 && holdout < 1.0)) return "holdout: must be in [0, 1)";
  if (!(heading_lever >= 0.0 && std::isfinite(heading_lever))) return "heading_lever: must be >= 0";
  if (!positive(robust_scale)) return "robust_scale: must be > 0";
  if (max_iterations < 1 || max_iterations > 1000) return "max_iterations: must be 1..1000";
  return "";
}

namespace {

struct Window {
  int recording = 0;
  double t0 = 0.0;
  PusherPath path;
  Eigen::Vector3d start;
  Eigen::Vector3d velocity;               // at t0, from the poses
  std::vector<Eigen::Vector3d> measured;  // at t0 + k sample_period, k = 1..K
  bool held_out = false;
};

// [m] The tip's gap to the footprint (negative: inside), the object at `pose`.
double tipGap(const Body& body, const Eigen::Vector3d& pose, const Eigen::Vector2d& tip,
              double radius) {
  const double c = std::cos(pose(2)), s = std::sin(pose(2));
  const Eigen::Vector2d d = tip - pose.head<2>();
  const Eigen::Vector2d w =
      Eigen::Vector2d(c * d.x() + s * d.y(), -s * d.x() + c * d.y()) - body.footprintCentre();
  const Eigen::Vector2d q = w.cwiseAbs() - body.footprint() / 2;
  const double outside = q.cwiseMax(0.0).norm(), inside = std::min(q.maxCoeff(), 0.0);
  return outside + inside - radius;
}

ContactParams contactParams(const IdentifyParams& p, double contact_friction) {
  ContactParams cp;
  cp.pusher_radius = p.pusher_radius;
  cp.contact_friction = contact_friction;
  // 2 ms steps, not the contact model's default 1 ms: the fitted centres and the windows' errors
  // agree to 0.1 mm (identify_test), at half the cost of every replay.
  cp.max_step = 2e-3;
  return cp;
}

int samplesPerWindow(const IdentifyParams& p) {
  return std::max(1, static_cast<int>(std::lround(p.window / p.sample_period)));
}

// [s] The object's velocity at a window's start: its poses' central difference over +-this. A
// replay from rest would lag the measured motion through the start's transient (about 0.02 s at
// pushing speeds: a millimetre), a bias the fit would take for friction.
constexpr double kVelocitySpan = 0.05;

Eigen::Vector3d velocityAt(const PoseLog& poses, double t) {
  const double a = std::max(poses.startTime(), t - kVelocitySpan);
  const double b = std::min(poses.endTime(), t + kVelocitySpan);
  return (poses.at(b) - poses.at(a)) / (b - a);
}

// The predicted poses of a window (K of them; a replay that ends early holds its last pose),
// less the shift that moved the body off a tip starting inside it: a tip found up to the tolerance
// inside is an offset between the two logs (motion capture's markers, a laser tracker's bias
// toward the faces it sees), and that offset is in every measured pose of the window. So the
// motion is compared, not the offset (it would otherwise be fitted as a rotation).
std::vector<Eigen::Vector3d> replay(const Body& body, double contact_friction,
                                    const IdentifyParams& p, const PusherPath& path,
                                    const Eigen::Vector3d& start, const Eigen::Vector3d& velocity) {
  ContactDynamics dyn(body, contactParams(p, contact_friction));
  ContactDynamics::Penetration shift;
  ContactState s0 = dyn.initialForPath(start, path, p.penetration_tolerance, &shift);
  namespace si = state_index;
  s0(si::kVx) = velocity(0);
  s0(si::kVy) = velocity(1);
  s0(si::kOmega) = velocity(2);
  const int k_max = samplesPerWindow(p);
  const double dt = p.window / k_max;
  const ContactResult r = dyn.simulate(pathPush(path), s0, path.startTime(), p.window, dt, false);
  std::vector<Eigen::Vector3d> out;
  for (int k = 1; k <= k_max; ++k) {
    const size_t i = std::min<size_t>(k, r.samples.size() - 1);
    out.push_back(r.samples[i].state.head<3>());
    out.back().head<2>() -= shift.body_shift;
  }
  return out;
}

double lever(const Body& body, const IdentifyParams& p) {
  return p.heading_lever > 0.0 ? p.heading_lever : body.footprint().maxCoeff() / 2;
}

// A window's residuals: 3 per compared sample (x, y, lever * heading), [m].
void residualsOf(const std::vector<Eigen::Vector3d>& predicted, const Window& w, double arm,
                 double* r) {
  for (size_t k = 0; k < predicted.size(); ++k) {
    r[3 * k] = predicted[k](0) - w.measured[k](0);
    r[3 * k + 1] = predicted[k](1) - w.measured[k](1);
    r[3 * k + 2] = arm * (predicted[k](2) - w.measured[k](2));
  }
}

// Ceres cost of one window. The prediction is the hybrid stick / slide / separate simulation of
// contact_dynamics.h, written for doubles; automatic differentiation would need that whole
// integrator templated on Ceres's Jet. Its derivatives are forward differences with a step (kStep)
// far above round-off: Ceres's own numeric differentiation steps relative to the value, down to
// 1.5e-8 at a coefficient of 0, where the replay's mode switches (resolved to the integration
// step) would make the difference quotient noise. Forward, not central: one replay per parameter
// instead of two, and an O(kStep) error in a Levenberg-Marquardt step's direction costs at most an
// iteration.
class WindowCost final : public ceres::CostFunction {
 public:
  static constexpr double kStep = 1e-3;

  WindowCost(const FrictionFamily& family, const IdentifyParams& p, const Window& w, bool fit_mu_c)
      : family_(family), p_(p), w_(w), fit_mu_c_(fit_mu_c), arm_(lever(family.nominal(), p)) {
    mutable_parameter_block_sizes()->push_back(family.size());
    if (fit_mu_c) mutable_parameter_block_sizes()->push_back(1);
    set_num_residuals(3 * samplesPerWindow(p));
  }

  bool Evaluate(double const* const* params, double* residuals, double** jacobians) const override {
    const int n = family_.size(), m = num_residuals();
    std::vector<double> shape(params[0], params[0] + n);
    double mu_c = fit_mu_c_ ? params[1][0] : p_.contact_friction;
    if (!predict(shape, mu_c, residuals)) return false;
    if (!jacobians) return true;
    std::vector<double> plus(m);
    for (int j = 0; j < n; ++j) {
      if (!jacobians[0]) break;
      const double x = shape[j];
      shape[j] = x + kStep;
      if (!predict(shape, mu_c, plus.data())) return false;
      shape[j] = x;
      for (int i = 0; i < m; ++i) jacobians[0][i * n + j] = (plus[i] - residuals[i]) / kStep;
    }
    if (fit_mu_c_ && jacobians[1]) {
      const double h = kStep * std::max(1.0, mu_c);
      if (!predict(shape, mu_c + h, plus.data())) return false;
      for (int i = 0; i < m; ++i) jacobians[1][i] = (plus[i] - residuals[i]) / h;
    }
    return true;
  }

 private:
  bool predict(const std::vector<double>& shape, double mu_c, double* r) const {
    try {
      residualsOf(replay(family_.apply(shape.data()), mu_c, p_, w_.path, w_.start, w_.velocity), w_,
                  arm_, r);
    } catch (const std::exception&) {
      return false;  // a body the family cannot build, or a replay that fails: Ceres steps back
    }
    return true;
  }

  const FrictionFamily& family_;
  const IdentifyParams& p_;
  const Window& w_;
  bool fit_mu_c_;
  double arm_;
};

class ProgressCallback final : public ceres::IterationCallback {
 public:
  explicit ProgressCallback(const std::function<void(const std::string&)>& out) : out_(out) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    std::ostringstream os;
    os << "identify: iteration " << s.iteration << ": cost " << s.cost << ", step " << s.step_norm
       << (s.step_is_successful ? "" : " (rejected)") << ", " << s.iteration_time_in_seconds
       << " s";
    out_(os.str());
    return ceres::SOLVER_CONTINUE;
  }

 private:
  const std::function<void(const std::string&)>& out_;
};

std::vector<Window> cutWindows(const Body& body, const PushRecording& rec, int index,
                               const IdentifyParams& p, IdentifyResult& result) {
  const PusherPath& tip = rec.tip;
  const PoseLog& poses = rec.poses;
  const double begin = std::max(tip.startTime(), poses.startTime());
  const double end = std::min(tip.endTime(), poses.endTime());
  if (!(end - begin >= p.window)) {
    std::ostringstream os;
    os << "recording " << index + 1 << ": the pusher log (" << tip.startTime() << " .. "
       << tip.endTime() << " s) and the pose log (" << poses.startTime() << " .. "
       << poses.endTime() << " s) do not overlap by a window of " << p.window << " s (same clock?)";
    throw PathError(os.str());
  }
  const int k_max = samplesPerWindow(p);
  const double dt = p.window / k_max, arm = lever(body, p);
  std::vector<Window> out;
  for (int i = 0;; ++i) {
    const double t0 = begin + i * p.window, t1 = t0 + p.window;
    if (t1 > end + 1e-9) break;
    const Eigen::Vector3d start = poses.at(t0), finish = poses.at(std::min(t1, end));
    Eigen::Vector2d q, v, a;
    tip.evaluate(t0, q, v, a);
    const double gap = tipGap(body, start, q, p.pusher_radius);
    const double motion =
        (finish.head<2>() - start.head<2>()).norm() + arm * std::abs(finish(2) - start(2));
    // The tip must move too: a resting robot's tracked box seems to move by the tracker's noise.
    Eigen::Vector2d q1;
    tip.evaluate(std::min(t1, end), q1, v, a);
    const double tip_motion = (q1 - q).norm();
    if (gap > p.contact_gap || motion < p.min_motion || tip_motion < p.min_motion) {
      ++result.windows_skipped;
      continue;
    }
    if (-gap > p.penetration_tolerance + 1e-6) {
      if (result.windows_refused++ == 0) {
        std::ostringstream os;
        os << "the tip starts " << -gap << " m inside the body at t = " << t0
           << " s (the penetration tolerance is " << p.penetration_tolerance << " m)";
        result.first_refusal = os.str();
      }
      continue;
    }
    Window w{index, t0, tip.window(t0, std::min(t1, end)), start, velocityAt(poses, t0), {}, false};
    // The tip must stay on the body throughout: a window in which it slides off a corner or backs
    // away moves the object a little without a push the model can replay, and both bodies miss it
    // alike (a push ending in a contact loss, the robot's re-approaches).
    bool touching = true;
    for (int k = 1; k <= k_max && touching; ++k) {
      const double tk = t0 + k * dt;
      w.measured.push_back(poses.at(tk));
      tip.evaluate(std::min(tk, end), q, v, a);
      touching = tipGap(body, w.measured.back(), q, p.pusher_radius) <= p.contact_gap;
    }
    if (!touching) {
      ++result.windows_skipped;
      continue;
    }
    out.push_back(std::move(w));
  }
  if (out.empty()) {
    std::ostringstream os;
    os << "recording " << index + 1 << ": no window of " << p.window << " s has the tip within "
       << p.contact_gap << " m of the body and the object moving (" << result.windows_skipped
       << " without, " << result.windows_refused << " refused"
       << (result.first_refusal.empty() ? "" : ": " + result.first_refusal) << ")";
    throw PathError(os.str());
  }
  const int held = static_cast<int>(std::floor(p.holdout * out.size()));
  if (p.holdout > 0.0 && held == static_cast<int>(out.size()))
    throw PathError("holdout: no window would be left to fit");
  for (size_t i = out.size() - held; i < out.size(); ++i) out[i].held_out = true;
  return out;
}

// Fits over the recordings' frame turns (identifyFriction): 4 recordings of a square box.
constexpr long kMaxTurnCombinations = 64;
// Levenberg-Marquardt iterations per combination in that search.
constexpr int kTurnSearchIterations = 5;

// The body frame turned by `angle` about its origin (the footprint's centre for a symmetric
// nominal): the same box, its faces renamed.
void turn(Window& w, double angle) {
  w.start(2) += angle;
  for (Eigen::Vector3d& m : w.measured) m(2) += angle;
}

// Fits the shape (and mu_c with params.fit_contact_friction) to the windows that are not held out,
// in place. `problem` (may be null) keeps the problem, for the covariance.
ceres::Solver::Summary solveFit(const FrictionFamily& family, const IdentifyParams& params,
                                const std::vector<Window>& windows, std::vector<double>& shape,
                                double& mu_c,
                                const std::function<void(const std::string&)>& progress,
                                ceres::Problem* problem = nullptr) {
  ceres::Problem local;
  ceres::Problem& pr = problem ? *problem : local;
  const bool fit_mu_c = params.fit_contact_friction;
  for (const Window& w : windows) {
    if (w.held_out) continue;
    const int m = 3 * samplesPerWindow(params);
    // Huber on the window's squared residual norm: a window whose RMS error exceeds
    // robust_scale counts linearly, not quadratically.
    auto* loss = new ceres::HuberLoss(params.robust_scale * std::sqrt(m));
    if (fit_mu_c)
      pr.AddResidualBlock(new WindowCost(family, params, w, true), loss, shape.data(), &mu_c);
    else
      pr.AddResidualBlock(new WindowCost(family, params, w, false), loss, shape.data());
  }
  ceres::Solver::Summary summary;
  if (pr.NumResidualBlocks() == 0) return summary;  // nothing to fit: not usable
  // The exponent's range: weights up to e^8 apart across the footprint — far beyond any real
  // box, yet bounded so that no trial body has a support without friction.
  for (int k = 0; k < family.size(); ++k) {
    pr.SetParameterLowerBound(shape.data(), k, -4.0);
    pr.SetParameterUpperBound(shape.data(), k, 4.0);
  }
  if (fit_mu_c) {
    pr.SetParameterLowerBound(&mu_c, 0, 0.01);
    pr.SetParameterUpperBound(&mu_c, 0, 10.0);
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = params.max_iterations;
  // Converged when an iteration lowers the cost by less than 0.01 %: the windows' errors are then
  // settled to far below their spread.
  options.function_tolerance = 1e-4;
  options.num_threads = std::max(1u, std::thread::hardware_concurrency());
  options.logging_type = ceres::SILENT;
  ProgressCallback callback(progress);
  if (progress) {
    options.callbacks.push_back(&callback);
    options.update_state_every_iteration = false;
  }
  ceres::Solve(options, &pr, &summary);
  return summary;
}

WindowError errorOf(const Window& w, const std::vector<Eigen::Vector3d>& predicted) {
  WindowError e;
  e.recording = w.recording;
  e.start = w.t0;
  e.held_out = w.held_out;
  e.position = (predicted.back().head<2>() - w.measured.back().head<2>()).norm();
  e.heading = std::abs(predicted.back()(2) - w.measured.back()(2));
  e.start_pose = w.start;
  e.measured = w.measured;
  e.predicted = predicted;
  return e;
}

}  // namespace

Eigen::Vector2d medianWindowError(const std::vector<WindowError>& windows, bool held_out) {
  std::vector<double> pos, head;
  for (const auto& w : windows)
    if (w.held_out == held_out) pos.push_back(w.position), head.push_back(w.heading);
  return {median(pos), median(head)};
}

IdentifyResult identifyFriction(const Body& nominal, const std::vector<PushRecording>& recordings,
                                const IdentifyParams& params,
                                const std::function<void(const std::string&)>& progress) {
  if (const std::string bad = params.validate(); !bad.empty())
    throw IdentifyError("identify: " + bad);
  const FrictionFamily family(nominal);
  IdentifyResult result(nominal);
  result.names = family.names();
  if (recordings.empty()) throw PathError("identify: no recording given");
  std::vector<Window> windows;
  for (size_t i = 0; i < recordings.size(); ++i) {
    std::vector<Window> w = cutWindows(nominal, recordings[i], static_cast<int>(i), params, result);
    std::move(w.begin(), w.end(), std::back_inserter(windows));
  }

  std::vector<double> shape(family.size(), 0.0);
  double mu_c = params.contact_friction;
  const bool fit_mu_c = params.fit_contact_friction;
  result.nominal_friction_centre = family.frictionCentre(shape.data());
  // Pushes recorded apart may each have the box's frame turned by a symmetry of its footprint: a
  // laser tells a square box's faces apart only by tracking them, so two recordings' trackers may
  // call different faces x. The nominal body, symmetric, cannot tell; a fitted one can. So every
  // combination of turns of the recordings after the first (multiples of the symmetry; at most
  // kMaxTurnCombinations) is fitted, and the one that fits best is kept (recording_turns).
  const double symmetry = nominal.rotationalSymmetry();
  result.recording_turns.assign(recordings.size(), 0.0);
  const int turns = params.search_turns && symmetry < 2 * M_PI - 1e-9
                        ? static_cast<int>(std::lround(2 * M_PI / symmetry))
                        : 1;
  long combinations = 1;
  for (size_t i = 1; i < recordings.size() && combinations <= kMaxTurnCombinations; ++i)
    combinations *= turns;
  if (combinations > kMaxTurnCombinations)
    throw IdentifyError("identify: " + std::to_string(recordings.size()) +
                        " recordings of a box with a symmetric footprint: at most " +
                        std::to_string(kMaxTurnCombinations) +
                        " combinations of their frames' turns are tried (fewer recordings)");
  if (combinations > 1) {
    double best_cost = INFINITY;
    std::vector<double> best_shape = shape, best_turns;
    double best_mu = mu_c;
    for (long c = 0; c < combinations; ++c) {
      std::vector<double> turn_of(recordings.size(), 0.0);
      for (long rest = c, i = 1; i < static_cast<long>(recordings.size()); ++i, rest /= turns)
        turn_of[i] = (rest % turns) * symmetry;
      std::vector<Window> turned = windows;
      for (Window& w : turned) turn(w, turn_of[w.recording]);
      std::vector<double> trial = shape;
      double trial_mu = mu_c;
      // A few iterations tell the turns apart (their costs differ severalfold); the final fit
      // below goes on from the best.
      IdentifyParams search = params;
      search.max_iterations = std::min(params.max_iterations, kTurnSearchIterations);
      const ceres::Solver::Summary fit = solveFit(family, search, turned, trial, trial_mu, {});
      if (progress) {
        std::ostringstream os;
        os << "identify: frames turned by";
        for (size_t i = 1; i < turn_of.size(); ++i) os << " " << turn_of[i];
        os << " rad: cost " << fit.final_cost;
        progress(os.str());
      }
      if (fit.IsSolutionUsable() && fit.final_cost < best_cost)
        best_cost = fit.final_cost, best_shape = trial, best_mu = trial_mu, best_turns = turn_of;
    }
    if (best_turns.empty())
      throw IdentifyError("identify: the solver found no usable solution for any turn");
    result.recording_turns = best_turns;
    for (Window& w : windows) turn(w, best_turns[w.recording]);
    shape = best_shape;
    mu_c = best_mu;
  }

  // The nominal body's errors, in the frames fitted (the same as in the logs': the turns are
  // symmetries of the nominal).
  for (const Window& w : windows)
    result.before.push_back(
        errorOf(w, replay(nominal, params.contact_friction, params, w.path, w.start, w.velocity)));

  const double* blocks[2] = {shape.data(), &mu_c};
  ceres::Problem problem;
  const ceres::Solver::Summary summary =
      solveFit(family, params, windows, shape, mu_c, progress, &problem);
  result.iterations = static_cast<int>(summary.iterations.size());
  result.solver_report = summary.BriefReport();
  if (!summary.IsSolutionUsable())
    throw IdentifyError("identify: the solver found no usable solution: " + summary.message);

  // Uncertainties: the Gauss-Newton covariance (J^T J)^-1 at the solution, scaled by the
  // residual variance (Ceres's is for unit-variance residuals). SVD: a direction the log cannot
  // tell (mu_c of a push that never slides) gets a huge variance rather than a failure.
  const int n = family.size() + (fit_mu_c ? 1 : 0);
  const double dof = std::max(1, summary.num_residuals_reduced - n);
  const double variance = 2.0 * summary.final_cost / dof;
  ceres::Covariance::Options copt;
  copt.algorithm_type = ceres::DENSE_SVD;
  copt.null_space_rank = -1;
  copt.min_reciprocal_condition_number = 1e-14;
  ceres::Covariance covariance(copt);
  std::vector<std::pair<const double*, const double*>> pairs = {{blocks[0], blocks[0]}};
  if (fit_mu_c) pairs.push_back({blocks[1], blocks[1]});
  Eigen::MatrixXd c_shape = Eigen::MatrixXd::Constant(family.size(), family.size(), NAN);
  double c_mu = NAN;
  if (covariance.Compute(pairs, &problem)) {
    covariance.GetCovarianceBlock(blocks[0], blocks[0], c_shape.data());
    if (fit_mu_c) covariance.GetCovarianceBlock(blocks[1], blocks[1], &c_mu);
  }
  c_shape *= variance;
  result.shape = shape;
  for (int k = 0; k < family.size(); ++k)
    result.shape_sigma.push_back(std::sqrt(std::max(0.0, c_shape(k, k))));
  if (fit_mu_c) {
    result.contact_friction = mu_c;
    result.contact_friction_sigma = std::sqrt(std::max(0.0, variance * c_mu));
  }
  result.body = family.apply(shape.data());
  result.friction_centre = family.frictionCentre(shape.data());
  // The centre's covariance through its derivative in the shape (cheap: no replay).
  Eigen::MatrixXd g(2, family.size());
  for (int k = 0; k < family.size(); ++k) {
    std::vector<double> up = shape, down = shape;
    up[k] += 1e-6;
    down[k] -= 1e-6;
    g.col(k) = (family.frictionCentre(up.data()) - family.frictionCentre(down.data())) / 2e-6;
  }
  const Eigen::Matrix2d c_centre = g * c_shape * g.transpose();
  result.friction_centre_sigma = c_centre.diagonal().cwiseMax(0.0).cwiseSqrt();

  for (const Window& w : windows) {
    WindowError e = errorOf(w, replay(result.body, mu_c, params, w.path, w.start, w.velocity));
    result.after.push_back(e);
  }
  return result;
}

}  // namespace point_push
