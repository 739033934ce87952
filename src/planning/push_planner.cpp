#include "point_push/planning/push_planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <sstream>

#include "point_push/mechanics/point_contact_model.h"
#include "point_push/mechanics/pusher.h"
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
  const double straight = distance(r) / r.task.speed;
  const double lo = std::max(1e-3, 0.2 * straight);
  return {lo, o.max_final_time > 0.0 ? std::max(o.max_final_time, 2 * lo)
                                     : 20.0 * (distance(r) + 1.0) / r.task.speed};
}

// The quasi-static curvature psi(phi) [rad/m] (Eq. 2.18) tabulated over [-phi_max, phi_max], and
// its inverse by interpolation: the object turns like a car whose steering is phi (Sec. 2.7).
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
  const int n = r.task.segments;
  Eigen::VectorXd z(n + 1);
  const double length = std::max(path.length(), 1e-6);
  for (int k = 0; k < n; ++k) z(k) = table.angleFor(path.curvature((k + 0.5) * length / n));
  z(n) = length / r.task.speed;
  return z;
}

// The fastest decay rate [1/s] of the omega transient, |d omega_dot / d omega|, over the allowed
// angles, at rest and at the steady state: RK4 steps are kept below its inverse.
double stiffestRate(const PointContactModel& model, const PlanRequest& r) {
  double rate = 1e-9;
  Eigen::Matrix4d A;
  Eigen::Vector4d b;
  for (double f : {-1.0, -0.5, 0.0, 0.5, 1.0}) {
    const double phi = f * r.task.max_angle;
    double w_star = 0.0;
    try {
      w_star = dynamicSteadyOmega(model, r.task.speed, phi);
    } catch (const NoSteadyStateError&) {
    }
    for (double w : {0.0, w_star}) {
      model.derivative(PushState(0.0, 0.0, 0.0, w), r.task.speed, phi, A, b);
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

std::string number(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

std::string poseText(const Eigen::Vector3d& p) {
  std::ostringstream os;
  os.precision(4);
  os << "(" << p(0) << " m, " << p(1) << " m, " << p(2) << " rad)";
  return os.str();
}

}  // namespace

std::optional<std::string> PushPlanner::validate(const PlanRequest& r) {
  const char* const fields[2][3] = {{"start.x", "start.y", "start.theta"},
                                    {"goal.x", "goal.y", "goal.theta"}};
  const Eigen::Vector3d* poses[2] = {&r.start, &r.goal};
  for (int p = 0; p < 2; ++p) {
    for (int i = 0; i < 3; ++i) {
      const double v = (*poses[p])(i), limit = i < 2 ? kMaxPlanCoordinate : kMaxPlanHeading;
      if (!(std::abs(v) <= limit))  // also NaN
        return std::string(fields[p][i]) + " must be finite and within +-" + number(limit) +
               (i < 2 ? " m" : " rad") + " (got " + number(v) + ")";
    }
  }
  if (!(r.task.speed >= kMinPlanSpeed && r.task.speed <= kMaxPlanSpeed))
    return "speed must be in [" + number(kMinPlanSpeed) + ", " + number(kMaxPlanSpeed) +
           "] m/s (got " + number(r.task.speed) +
           "; below the minimum the integration steps grow as 1/v^2)";
  if (r.task.segments < 1 || r.task.segments > kMaxPlanSegments)
    return "segments must be between 1 and " + std::to_string(kMaxPlanSegments) + " (got " +
           std::to_string(r.task.segments) + ")";
  if (!isValidMaxAngle(r.task.max_angle))
    return "max_angle must be in (0, pi/2) rad (Eq. 3.9: atan of the contact friction; got " +
           number(r.task.max_angle) + ")";
  if (distance(r) > kMaxPlanDistance)
    return "goal must be within " + number(kMaxPlanDistance) + " m of start (got " +
           number(distance(r)) + " m): plan a push as a local manoeuvre";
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
    case PlanStatus::kDeadline:
      return "deadline";
    case PlanStatus::kCancelled:
      return "cancelled";
  }
  return "?";
}

PushPlanner::PushPlanner(const Body& body, const PlannerOptions& options)
    : body_(body), options_(options) {
  if (!(options.rk4_step > 0.0) || !(options.position_tolerance > 0.0) ||
      !(options.angle_tolerance > 0.0) || options.max_iterations < 1 ||
      !(options.max_final_time >= 0.0) ||
      !(options.time_limit >= 0.0 && std::isfinite(options.time_limit)))
    throw PlanningError(
        "planner options: rk4_step, tolerances and max_iterations must be > 0, max_final_time >= "
        "0, time_limit "
        "finite and >= 0");
  if (options.linear_solver != "dense" && options.linear_solver != "mumps")
    throw PlanningError("planner options: linear_solver must be dense or mumps, not \"" +
                        options.linear_solver + "\"");
}

namespace {

// Everything one plan() or planNelderMead() call shares: the model, the starts, the shooting map.
struct Setup {
  Setup(const Body& body, const PlanRequest& r, const PlannerOptions& o)
      : model(body), table(body, r.task.max_angle) {
    // Deterministic starts: a warm start, the Dubins guess at 80 % of the quasi-static turning
    // limit, a tighter one (half the radius: transients let the dynamic object turn tighter than
    // the steady state does), a gentler one (1.5 x), and pushing straight for 1.1 x the straight
    // time.
    warm = static_cast<int>(r.warm_start.size()) == r.task.segments + 1;
    if (warm)
      starts.push_back(Eigen::Map<const Eigen::VectorXd>(r.warm_start.data(), r.task.segments + 1));
    const double radius = 1.0 / std::max(table.maxCurvature() * 0.8, 1e-6);
    starts.push_back(dubinsGuess(r, table, radius));
    starts.push_back(dubinsGuess(r, table, 0.5 * radius));  // tighter than quasi-static allows
    starts.push_back(dubinsGuess(r, table, 1.5 * radius));
    Eigen::VectorXd straight = Eigen::VectorXd::Zero(r.task.segments + 1);
    straight(r.task.segments) = std::max(1.1 * distance(r) / r.task.speed, 1.0);
    starts.push_back(straight);
    const auto [lo, hi] = timeBounds(r, o);
    for (auto& z : starts) {
      z.head(r.task.segments) =
          z.head(r.task.segments).cwiseMax(-r.task.max_angle).cwiseMin(r.task.max_angle);
      z(r.task.segments) = std::clamp(z(r.task.segments), lo, hi);
    }
    // Steps per segment fixed once from the first start, so every start sees the same map.
    const double h = std::min(o.rk4_step, 1.0 / stiffestRate(model, r));
    const int m = std::max(
        1, static_cast<int>(std::ceil(starts.front()(r.task.segments) / (r.task.segments * h))));
    shooting.emplace(model, r, m, o.heading_on_circle);
  }
  PointContactModel model;
  CurvatureTable table;
  std::vector<Eigen::VectorXd> starts;
  bool warm = false;  // starts.front() is the caller's warm start
  std::optional<PushShooting> shooting;
};

void fill(PlanResult& out, const PushShooting& s, const Eigen::VectorXd& z, const PlanRequest& r) {
  const int n = r.task.segments;
  out.angles.assign(z.data(), z.data() + n);
  out.final_time = z(n);
  out.terminal_error = s.terminalError(z);
  const PushState& f = s.finalState(z);
  out.final_pose = f.head<3>();
  out.path = s.path(z);
}

// Headings wrapped into [-pi, pi] when they are compared on the circle (the same request for the
// solver, better conditioned); left as given otherwise, where the number of turns matters.
PlanRequest normalised(PlanRequest r, const PlannerOptions& o) {
  if (o.heading_on_circle) {
    for (Eigen::Vector3d* p : {&r.start, &r.goal})
      if (std::abs((*p)(2)) > M_PI) (*p)(2) = std::remainder((*p)(2), 2 * M_PI);
  }
  return r;
}

// The part every planning method shares: refuse a bad request, answer a start that is already
// the goal, build the starts and the shooting map, refuse a map too costly to evaluate, time the
// whole call.
template <class Solve>
PlanResult timedPlan(const Body& body, const PlannerOptions& o, const PlanRequest& request,
                     const Solve& solve) {
  const auto t0 = Clock::now();
  PlanResult out;
  if (const auto bad = PushPlanner::validate(request)) {
    out.message = *bad;
    return out;
  }
  const PlanRequest r = normalised(request, o);
  // Already there: no push is needed, and none exists that ends where it starts in a time as
  // short as t_lo (the contact moves at v from t = 0).
  Eigen::Vector3d at_start = r.start - r.goal;
  if (o.heading_on_circle) at_start(2) = std::remainder(at_start(2), 2 * M_PI);
  if (reached(at_start, o)) {
    out.status = PlanStatus::kSolved;
    out.success = true;
    out.message = "start is within the tolerances of the goal: nothing to push (t_f = 0)";
    out.angles.assign(r.task.segments, 0.0);
    out.final_pose = r.start;
    out.terminal_error = at_start;
    out.path = {Eigen::Vector4d(0.0, r.start(0), r.start(1), r.start(2))};
    out.solve_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    return out;
  }
  Setup setup(body, r, o);
  const long steps = static_cast<long>(setup.shooting->steps()) * r.task.segments;
  if (steps * (r.task.segments + 1) > kMaxPlanWork) {
    std::ostringstream os;
    os << "speed " << r.task.speed << " m/s, goal distance " << distance(r) << " m and segments "
       << r.task.segments << " need " << steps << " RK4 steps x " << r.task.segments + 1
       << " sensitivities per evaluation, beyond the "
       << "planner's limit of " << kMaxPlanWork << ": push faster, nearer or with fewer segments";
    out.message = os.str();
    return out;
  }
  const auto [t_lo, t_hi] = timeBounds(r, o);
  solve(r, setup, *setup.shooting, t_lo, t_hi, out);
  out.solve_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  return out;
}

}  // namespace

PlanResult PushPlanner::plan(const PlanRequest& request, const std::atomic<bool>* cancel) const {
  const auto t0 = Clock::now();
  return timedPlan(
      body_, options_, request,
      [&](const PlanRequest& r, Setup& setup, const PushShooting& shooting, double t_lo,
          double t_hi, PlanResult& out) {
        const TimeOptimalPushProblem problem(shooting, t_lo, t_hi);
        IpoptSettings settings;
        settings.max_iter = options_.max_iterations;
        settings.linear_solver = options_.linear_solver;
        if (options_.time_limit > 0.0)
          settings.deadline = t0 + std::chrono::duration_cast<Clock::duration>(
                                       std::chrono::duration<double>(options_.time_limit));
        settings.cancel = cancel;
        std::optional<Eigen::VectorXd> best;
        Eigen::VectorXd closest = setup.starts.front();
        double closest_error = weightedError(shooting.terminalError(closest));
        bool stopped = false;  // by the deadline or the cancel flag
        // The first start (the warm start, else the quasi-static Dubins guess) alone, unless it
        // fails to reach the goal or reaches it only by an extra full turn (a Dubins guess loops
        // when the goal is too close for the quasi-static turning radius, where the dynamic model
        // may still turn directly): then the others are tried. multi_start tries them all.
        int agreeing = 0;  // solved starts whose final time is within 0.1 % of the best
        auto loops = [&](const Eigen::VectorXd& z) {
          return std::abs(shooting.finalState(z)(2) - r.goal(2)) > M_PI;
        };
        for (size_t i = 0; i < setup.starts.size() && agreeing < 2 && !stopped; ++i) {
          if (i > 0 && best && !options_.multi_start && !loops(*best)) break;
          const bool warm = i == 0 && setup.warm;
          const NlpSolution sol =
              solveWithIpopt(problem, setup.starts[i], warm ? settings.warmStart() : settings);
          out.iterations += sol.iterations;
          stopped = sol.stopped;
          const Eigen::Vector3d e = shooting.terminalError(sol.x);
          if (reached(e, options_)) {
            const double tf = sol.x(r.task.segments);
            if (!best || tf < (*best)(r.task.segments) * (1 - 1e-3)) {
              best = sol.x, agreeing = 1;
            } else {
              if (tf < (*best)(r.task.segments)) best = sol.x;
              if (std::abs(tf - (*best)(r.task.segments)) <= 1e-3 * tf) ++agreeing;
            }
          } else if (weightedError(e) < closest_error) {
            closest = sol.x, closest_error = weightedError(e);
          }
        }
        if (!best && !stopped) {
          // No start converged to the goal: look for the closest pose the pushes can reach. Far
          // goals (e.g. 14 m away at 0.1 m/s, N = 6) end here although reachable: the time-optimal
          // solves run out of iterations far from the goal, while the unconstrained closest
          // approach lands on it. Reached is judged by the terminal error alone, whichever problem
          // found it; a time-optimal solve warm-started there then shortens t_f when it can.
          const ClosestApproachProblem nearest(shooting, t_lo, t_hi);
          const NlpSolution sol = solveWithIpopt(nearest, closest, settings);
          out.iterations += sol.iterations;
          stopped = sol.stopped;
          if (weightedError(shooting.terminalError(sol.x)) < closest_error)
            closest = sol.x, closest_error = weightedError(shooting.terminalError(sol.x));
          if (reached(shooting.terminalError(closest), options_)) {
            best = closest;
            if (!stopped) {
              const NlpSolution faster = solveWithIpopt(problem, closest, settings.warmStart());
              out.iterations += faster.iterations;
              if (reached(shooting.terminalError(faster.x), options_) &&
                  faster.x(r.task.segments) < (*best)(r.task.segments))
                best = faster.x;
            }
          }
        }
        std::ostringstream os;
        os.precision(4);
        if (best) {
          fill(out, shooting, *best, r);
          out.status = PlanStatus::kSolved;
          out.success = true;
        } else if (stopped) {
          fill(out, shooting, closest, r);
          const bool cancelled = cancel != nullptr && cancel->load();
          out.status = cancelled ? PlanStatus::kCancelled : PlanStatus::kDeadline;
          const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
          if (cancelled)
            os << "cancelled after " << elapsed << " s";
          else
            os << "deadline: stopped at the planner's time limit of " << options_.time_limit
               << " s";
          os << " without reaching goal " << poseText(r.goal) << "; the closest pose so far is "
             << poseText(out.final_pose) << ", error " << poseText(out.terminal_error);
          out.message = os.str();
        } else {
          fill(out, shooting, closest, r);
          out.status = PlanStatus::kUnreachable;
          os << "goal " << poseText(r.goal) << " not reached with |phi| <= " << r.task.max_angle
             << " rad over " << r.task.segments << " segments at " << r.task.speed
             << " m/s; the closest pose reached is " << poseText(out.final_pose) << ", error "
             << poseText(out.terminal_error) << " (tolerances " << options_.position_tolerance
             << " m, " << options_.angle_tolerance << " rad)";
          out.message = os.str();
        }
      });
}

PlanResult PushPlanner::planNelderMead(const PlanRequest& request) const {
  return timedPlan(
      body_, options_, request,
      [&](const PlanRequest& r, Setup& setup, const PushShooting& shooting, double t_lo,
          double t_hi, PlanResult& out) {
        // Sec. 3.2: the terminal constraint as a penalty. An exact (L1) penalty: its weight, 100
        // s/m, exceeds the constraint's multiplier (about 1/v = 10 s/m here), so the penalised
        // minimum is the constrained one.
        constexpr double kPenalty = 100.0;
        auto cost = [&](const Eigen::VectorXd& z) {
          const Eigen::Vector3d e = shooting.terminalError(z, nullptr, false);
          return z(r.task.segments) +
                 kPenalty * (std::abs(e(0)) + std::abs(e(1)) + kHeadingWeight * std::abs(e(2)));
        };
        Eigen::VectorXd lo(r.task.segments + 1), hi(r.task.segments + 1);
        lo.head(r.task.segments).setConstant(-r.task.max_angle);
        hi.head(r.task.segments).setConstant(r.task.max_angle);
        lo(r.task.segments) = t_lo;
        hi(r.task.segments) = t_hi;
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

std::vector<Eigen::Vector4d> PushPlanner::predict(const PlanRequest& r,
                                                  const std::vector<double>& angles,
                                                  double final_time) const {
  if (const auto bad = validate(r)) throw PlanningError("predict: " + *bad);
  if (static_cast<int>(angles.size()) != r.task.segments || !(final_time > 0.0))
    throw PlanningError("predict: need one angle per segment and a final time > 0");
  const PointContactModel model(body_);
  const int m =
      std::max(1, static_cast<int>(std::ceil(final_time / (r.task.segments * options_.rk4_step))));
  const PushShooting shooting(model, r, m);
  Eigen::VectorXd z(r.task.segments + 1);
  for (int k = 0; k < r.task.segments; ++k) z(k) = angles[k];
  z(r.task.segments) = final_time;
  return shooting.path(z);
}

}  // namespace point_push
