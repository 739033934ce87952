#include "point_push/planning/push_planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <sstream>

#include "point_push/mechanics/point_contact_model.h"
#include "point_push/mechanics/quasi_static_model.h"
#include "point_push/mechanics/steady_state.h"
#include "point_push/planning/dubins.h"
#include "point_push/planning/nelder_mead.h"
#include "point_push/planning/push_problem.h"

namespace point_push {
namespace {

using Clock = std::chrono::steady_clock;

double distance(const PlanRequest& r) { return (r.goal.head<2>() - r.start.head<2>()).norm(); }

// Bounds on t_f [s]: the contact moves at v, so the object cannot arrive in much less than the
// straight-line time; the upper bound leaves room for a full loop and a half around the goal.
std::pair<double, double> timeBounds(const PlanRequest& r, const PlannerOptions& o) {
  const double straight = distance(r) / r.speed;
  const double lo = std::max(1e-3, 0.2 * straight);
  return {lo,
          o.max_final_time > 0.0 ? std::max(o.max_final_time, 2 * lo) : 20.0 * (distance(r) + 1.0) / r.speed};
}

// The quasi-static curvature psi(phi) [rad/m] (Eq. 2.18) tabulated over [-phi_max, phi_max], and its
// inverse by interpolation: the object turns like a car whose steering is phi (Sec. 2.7).
class CurvatureTable {
 public:
  CurvatureTable(const Body& body, double max_angle) {
    const QuasiStaticModel q(body);
    for (int i = 0; i <= kSamples; ++i) {
      phi_.push_back(max_angle * (2.0 * i / kSamples - 1.0));
      psi_.push_back(q.psi(phi_.back()));
    }
  }
  double maxCurvature() const { return std::min(std::abs(psi_.front()), std::abs(psi_.back())); }
  /// The angle whose psi is nearest to kappa (clamped to the table).
  double angleFor(double kappa) const {
    size_t best = 0;
    for (size_t i = 1; i < psi_.size(); ++i)
      if (std::abs(psi_[i] - kappa) < std::abs(psi_[best] - kappa)) best = i;
    // Refine linearly towards the neighbour on the other side of kappa.
    for (size_t j : {best > 0 ? best - 1 : best, best + 1 < psi_.size() ? best + 1 : best}) {
      if (j == best) continue;
      if ((psi_[best] - kappa) * (psi_[j] - kappa) <= 0.0 && psi_[j] != psi_[best])
        return phi_[best] + (phi_[j] - phi_[best]) * (kappa - psi_[best]) / (psi_[j] - psi_[best]);
    }
    return phi_[best];
  }

 private:
  static constexpr int kSamples = 64;
  std::vector<double> phi_, psi_;
};

// A Dubins path for the object with turning radius `radius`, sampled at each segment's middle
// and turned into pushing angles through the quasi-static curvature: the thesis's suggested
// starting point (ch. 2.7). Final time: the path length at speed v.
Eigen::VectorXd dubinsGuess(const PlanRequest& r, const CurvatureTable& table, double radius) {
  const DubinsPath path = shortestDubinsPath(r.start, r.goal, radius);
  const int n = r.segments;
  Eigen::VectorXd z(n + 1);
  const double length = std::max(path.length(), 1e-6);
  for (int k = 0; k < n; ++k) z(k) = table.angleFor(path.curvature((k + 0.5) * length / n));
  z(n) = length / r.speed;
  return z;
}

// The fastest decay rate [1/s] of the omega transient, |d omega_dot / d omega|, over the allowed
// angles, at rest and at the steady state: RK4 steps are kept below its inverse.
double stiffestRate(const PointContactModel& model, const PlanRequest& r) {
  double rate = 1e-9;
  Eigen::Matrix4d A;
  Eigen::Vector4d b;
  for (double f : {-1.0, -0.5, 0.0, 0.5, 1.0}) {
    const double phi = f * r.max_angle;
    double w_star = 0.0;
    try {
      w_star = dynamicSteadyOmega(model, r.speed, phi);
    } catch (const NoSteadyStateError&) {
    }
    for (double w : {0.0, w_star}) {
      model.derivative(PushState(0.0, 0.0, 0.0, w), r.speed, phi, A, b);
      rate = std::max(rate, std::abs(A(3, 3)));
    }
  }
  return rate;
}

bool reached(const Eigen::Vector3d& e, const PlannerOptions& o) {
  return std::abs(e(0)) <= o.position_tolerance && std::abs(e(1)) <= o.position_tolerance &&
         std::abs(e(2)) <= o.angle_tolerance;
}

double weightedError(const Eigen::Vector3d& e) {
  return Eigen::Vector3d(e(0), e(1), kHeadingWeight * e(2)).norm();
}

std::string poseText(const Eigen::Vector3d& p) {
  std::ostringstream os;
  os.precision(4);
  os << "(" << p(0) << " m, " << p(1) << " m, " << p(2) << " rad)";
  return os.str();
}

}  // namespace

std::optional<std::string> PushPlanner::validate(const PlanRequest& r) {
  if (!r.start.allFinite()) return std::string("start pose is not finite");
  if (!r.goal.allFinite()) return std::string("goal pose is not finite");
  if (!(r.speed > 0.0) || !std::isfinite(r.speed))
    return std::string("speed must be a finite number > 0 m/s");
  if (r.segments < 1 || r.segments > kMaxPlanSegments)
    return "segments must be between 1 and " + std::to_string(kMaxPlanSegments);
  if (!(r.max_angle > 0.0 && r.max_angle < M_PI / 2))
    return std::string("max_angle must be in (0, pi/2) rad (Eq. 3.9: atan of the contact friction)");
  return std::nullopt;
}

const char* toString(PlanStatus s) {
  switch (s) {
    case PlanStatus::kSolved:
      return "solved";
    case PlanStatus::kUnreachable:
      return "unreachable";
    case PlanStatus::kInvalidRequest:
      return "invalid request";
  }
  return "?";
}

PushPlanner::PushPlanner(const Body& body, const PlannerOptions& options) : body_(body), options_(options) {
  if (!(options.rk4_step > 0.0) || !(options.position_tolerance > 0.0) || !(options.angle_tolerance > 0.0) ||
      options.max_iterations < 1 || !(options.max_final_time >= 0.0))
    throw BodyError(
        "planner options: rk4_step, tolerances and max_iterations must be > 0, max_final_time >= 0");
  if (options.linear_solver != "dense" && options.linear_solver != "mumps")
    throw BodyError("planner options: linear_solver must be dense or mumps, not \"" + options.linear_solver + "\"");
}

namespace {

// Everything one plan() or planNelderMead() call shares: the model, the starts, the shooting map.
struct Setup {
  Setup(const Body& body, const PlanRequest& r, const PlannerOptions& o)
      : model(body), table(body, r.max_angle) {
    // Deterministic starts: a warm start, the Dubins guess at 80 % of the quasi-static turning
    // limit, a tighter one (half the radius: transients let the dynamic object turn tighter than
    // the steady state does), a gentler one (1.5 x), and pushing straight for 1.1 x the straight time.
    warm = static_cast<int>(o.warm_start.size()) == r.segments + 1;
    if (warm) starts.push_back(Eigen::Map<const Eigen::VectorXd>(o.warm_start.data(), r.segments + 1));
    const double radius = 1.0 / std::max(table.maxCurvature() * 0.8, 1e-6);
    starts.push_back(dubinsGuess(r, table, radius));
    starts.push_back(dubinsGuess(r, table, 0.5 * radius));  // tighter than quasi-static allows
    starts.push_back(dubinsGuess(r, table, 1.5 * radius));
    Eigen::VectorXd straight = Eigen::VectorXd::Zero(r.segments + 1);
    straight(r.segments) = std::max(1.1 * distance(r) / r.speed, 1.0);
    starts.push_back(straight);
    const auto [lo, hi] = timeBounds(r, o);
    for (auto& z : starts) {
      z.head(r.segments) = z.head(r.segments).cwiseMax(-r.max_angle).cwiseMin(r.max_angle);
      z(r.segments) = std::clamp(z(r.segments), lo, hi);
    }
    // Steps per segment fixed once from the first start, so every start sees the same map.
    const double h = std::min(o.rk4_step, 1.0 / stiffestRate(model, r));
    const int m = std::max(1, static_cast<int>(std::ceil(starts.front()(r.segments) / (r.segments * h))));
    shooting.emplace(model, r, m, o.heading_on_circle);
  }
  PointContactModel model;
  CurvatureTable table;
  std::vector<Eigen::VectorXd> starts;
  bool warm = false;  // starts.front() is the caller's warm start
  std::optional<PushShooting> shooting;
};

void fill(PlanResult& out, const PushShooting& s, const Eigen::VectorXd& z, const PlanRequest& r) {
  const int n = r.segments;
  out.angles.assign(z.data(), z.data() + n);
  out.final_time = z(n);
  out.terminal_error = s.terminalError(z);
  const PushState& f = s.finalState(z);
  out.final_pose = f.head<3>();
  out.path = s.path(z);
}

// The part every planning method shares: refuse a bad request, build the starts and the shooting
// map, time the whole call.
template <class Solve>
PlanResult timedPlan(const Body& body, const PlannerOptions& o, const PlanRequest& r, const Solve& solve) {
  const auto t0 = Clock::now();
  PlanResult out;
  if (const auto bad = PushPlanner::validate(r)) {
    out.message = *bad;
    return out;
  }
  Setup setup(body, r, o);
  const auto [t_lo, t_hi] = timeBounds(r, o);
  solve(setup, *setup.shooting, t_lo, t_hi, out);
  out.solve_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return out;
}

}  // namespace

PlanResult PushPlanner::plan(const PlanRequest& r) const {
  return timedPlan(
      body_, options_, r,
      [&](Setup& setup, const PushShooting& shooting, double t_lo, double t_hi, PlanResult& out) {
        const TimeOptimalPushProblem problem(shooting, t_lo, t_hi);
        IpoptSettings settings;
        settings.max_iter = options_.max_iterations;
        settings.linear_solver = options_.linear_solver;
        std::optional<Eigen::VectorXd> best;
        Eigen::VectorXd closest = setup.starts.front();
        double closest_error = weightedError(shooting.terminalError(closest));
        // The first start (the warm start, else the quasi-static Dubins guess) alone, unless it fails to
        // reach the goal or reaches it only by an extra full turn (a Dubins guess loops when the goal is
        // too close for the quasi-static turning radius, where the dynamic model may still turn directly):
        // then the others are tried. multi_start tries them all.
        int agreeing = 0;  // solved starts whose final time is within 0.1 % of the best
        auto loops = [&](const Eigen::VectorXd& z) {
          return std::abs(shooting.finalState(z)(2) - r.goal(2)) > M_PI;
        };
        for (size_t i = 0; i < setup.starts.size() && agreeing < 2; ++i) {
          if (i > 0 && best && !options_.multi_start && !loops(*best)) break;
          const bool warm = i == 0 && setup.warm;
          const NlpSolution sol =
              solveWithIpopt(problem, setup.starts[i], warm ? settings.warmStart() : settings);
          out.iterations += sol.iterations;
          const Eigen::Vector3d e = shooting.terminalError(sol.x);
          if (reached(e, options_)) {
            const double tf = sol.x(r.segments);
            if (!best || tf < (*best)(r.segments) * (1 - 1e-3)) {
              best = sol.x, agreeing = 1;
            } else {
              if (tf < (*best)(r.segments)) best = sol.x;
              if (std::abs(tf - (*best)(r.segments)) <= 1e-3 * tf) ++agreeing;
            }
          } else if (weightedError(e) < closest_error) {
            closest = sol.x, closest_error = weightedError(e);
          }
        }
        if (best) {
          fill(out, shooting, *best, r);
          out.status = PlanStatus::kSolved;
          out.success = true;
        } else {
          // Unreachable from every start: report the closest pose the pushes can reach.
          const ClosestApproachProblem nearest(shooting, t_lo, t_hi);
          const NlpSolution sol = solveWithIpopt(nearest, closest, settings);
          out.iterations += sol.iterations;
          const Eigen::VectorXd z =
              weightedError(shooting.terminalError(sol.x)) < closest_error ? sol.x : closest;
          fill(out, shooting, z, r);
          out.status = PlanStatus::kUnreachable;
          std::ostringstream os;
          os.precision(4);
          os << "goal " << poseText(r.goal) << " not reached with |phi| <= " << r.max_angle << " rad over "
             << r.segments << " segments at " << r.speed << " m/s; the closest pose reached is "
             << poseText(out.final_pose) << ", error " << poseText(out.terminal_error);
          out.message = os.str();
        }
      });
}

PlanResult PushPlanner::planNelderMead(const PlanRequest& r) const {
  return timedPlan(
      body_, options_, r,
      [&](Setup& setup, const PushShooting& shooting, double t_lo, double t_hi, PlanResult& out) {
        // Sec. 3.2: the terminal constraint as a penalty. An exact (L1) penalty: its weight, 100 s/m,
        // exceeds the constraint's multiplier (about 1/v = 10 s/m here), so the penalised minimum is
        // the constrained one.
        constexpr double kPenalty = 100.0;
        auto cost = [&](const Eigen::VectorXd& z) {
          const Eigen::Vector3d e = shooting.terminalError(z, nullptr, false);
          return z(r.segments) +
                 kPenalty * (std::abs(e(0)) + std::abs(e(1)) + kHeadingWeight * std::abs(e(2)));
        };
        Eigen::VectorXd lo(r.segments + 1), hi(r.segments + 1);
        lo.head(r.segments).setConstant(-r.max_angle);
        hi.head(r.segments).setConstant(r.max_angle);
        lo(r.segments) = t_lo;
        hi(r.segments) = t_hi;
        NelderMeadOptions nm;
        const NelderMeadResult res = nelderMead(cost, setup.starts.front(), nm, &lo, &hi);
        out.iterations = res.iterations;
        fill(out, shooting, res.x, r);
        out.success = reached(out.terminal_error, options_);
        out.status = out.success ? PlanStatus::kSolved : PlanStatus::kUnreachable;
        if (!out.success)
          out.message = "Nelder-Mead stopped " +
                        std::string(res.converged ? "converged" : "at its evaluation limit") +
                        " with terminal error " + poseText(out.terminal_error);
      });
}

std::vector<Eigen::Vector4d> PushPlanner::predict(const PlanRequest& r, const std::vector<double>& angles,
                                                  double final_time) const {
  if (const auto bad = validate(r)) throw BodyError("predict: " + *bad);
  if (static_cast<int>(angles.size()) != r.segments || !(final_time > 0.0))
    throw BodyError("predict: need one angle per segment and a final time > 0");
  const PointContactModel model(body_);
  const int m = std::max(1, static_cast<int>(std::ceil(final_time / (r.segments * options_.rk4_step))));
  const PushShooting shooting(model, r, m);
  Eigen::VectorXd z(r.segments + 1);
  for (int k = 0; k < r.segments; ++k) z(k) = angles[k];
  z(r.segments) = final_time;
  return shooting.path(z);
}

}  // namespace point_push
