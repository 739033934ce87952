#include "point_push/planning/rolling_problem.h"

#include <chrono>
#include <cmath>
#include <sstream>
#include <unsupported/Eigen/AutoDiff>

#include "../mechanics/contact_equations.h"
#include "point_push/planning/push_planner.h"

namespace point_push {

namespace {

constexpr int kMaxSegments = 31;  // N + 1 <= 32 derivatives
// Forward-mode derivatives with respect to the N angular velocities and t_f, in a fixed-size
// vector (8, 16 or 32 entries, the unused ones zero): with a dynamic size, the constants'
// derivative vectors are empty and Eigen's AutoDiffScalar adds vectors of different sizes inside
// expressions (an assertion in debug builds, wrong derivatives in release builds).
template <int D>
using ADn = Eigen::AutoDiffScalar<Eigen::Matrix<double, D, 1>>;
template <class T>
using State = Eigen::Matrix<T, 9, 1>;

namespace ce = contact_equations;
namespace si = state_index;

contact_equations::Face faceOf(const Body& body) {
  const Eigen::Vector2d n = -*body.contactFaceNormal();  // outward
  const Eigen::Vector2d half = body.footprint() / 2.0;
  const double d = (std::abs(n.x()) > 0.5 ? half.x() : half.y()) + n.dot(body.footprintCentre());
  return {n, Eigen::Vector2d(-n.y(), n.x()), d};
}

// The contact face's half length and the tangent coordinate of its middle.
std::pair<double, double> faceExtent(const Body& body, const ce::Face& face) {
  const Eigen::Vector2d half = body.footprint() / 2.0;
  return {std::abs(face.n_b.x()) > 0.5 ? half.y() : half.x(), face.t_b.dot(body.footprintCentre())};
}

// d/dt of the first 9 state entries for the robot's (v, omega) in sticking contact.
template <class T>
State<T> rate(const Body& body, const ce::Face& face, double r, double k, const State<T>& s,
              double v, const T& omega) {
  using std::cos;
  using std::sin;
  const ce::Vec2<T> heading(cos(s(si::kGamma)), sin(s(si::kGamma)));
  const ce::Command<T> cmd{v * heading, v * omega * ce::perp<T>(heading), omega, T(0.0)};
  const ce::Solution<T> sol =
      ce::solve<T>(body, face, r, std::numeric_limits<double>::infinity(), k,
                   kDefaultFrictionRegularisation, s, cmd, ContactMode::Stick, 1.0);
  State<T> d;
  d(si::kX) = s(si::kVx), d(si::kY) = s(si::kVy), d(si::kTheta) = s(si::kOmega);
  d.template segment<3>(si::kVx) = sol.acc;
  d.template segment<2>(si::kPx) = cmd.velocity;
  d(si::kGamma) = omega;
  return d;
}

}  // namespace

std::string RollingPlanRequest::validate() const {
  if (!start.allFinite() || !goal.allFinite()) return "start and goal must be finite";
  // The push planner's limits (push_planner.h), for the same reasons.
  for (const Eigen::Vector3d* p : {&start, &goal}) {
    if (p->head<2>().cwiseAbs().maxCoeff() > kMaxPlanCoordinate ||
        std::abs((*p)(2)) > kMaxPlanHeading) {
      std::ostringstream os;
      os << (p == &start ? "start" : "goal") << ": |x|, |y| must be <= " << kMaxPlanCoordinate
         << " m and |theta| <= " << kMaxPlanHeading << " rad";
      return os.str();
    }
  }
  if ((goal.head<2>() - start.head<2>()).norm() > kMaxPlanDistance)
    return "goal: must be within " + std::to_string(static_cast<int>(kMaxPlanDistance)) +
           " m of start";
  if (!(speed >= kMinPlanSpeed && speed <= kMaxPlanSpeed)) {
    std::ostringstream os;
    os << "speed: must be in [" << kMinPlanSpeed << ", " << kMaxPlanSpeed << "] m/s";
    return os.str();
  }
  if (segments < 1 || segments > kMaxSegments)
    return "segments: must be in 1.." + std::to_string(kMaxSegments);
  if (!(robot_radius > 0.0 && robot_radius <= 2.0)) return "robot_radius: must be in (0, 2] m";
  if (!(max_omega > 0.0 && std::isfinite(max_omega))) return "max_omega: must be > 0 rad/s";
  if (!(max_final_time > 0.0 && std::isfinite(max_final_time)))
    return "max_final_time: must be > 0 s";
  return "";
}

RollingPushProblem::RollingPushProblem(const Body& body, const RollingPlanRequest& request,
                                       const RollingPlannerOptions& options, int steps_per_segment)
    : body_(body), req_(request), opt_(options), steps_(steps_per_segment) {
  if (!body.contactFaceNormal())
    throw PlanningError("rolling planner: the contact must be on a face");
}

int RollingPushProblem::numVariables() const { return req_.segments + 1; }

void RollingPushProblem::bounds(Eigen::VectorXd& x_lo, Eigen::VectorXd& x_hi, Eigen::VectorXd& g_lo,
                                Eigen::VectorXd& g_hi) const {
  const int n = req_.segments;
  x_lo.setConstant(n + 1, -req_.max_omega);
  x_hi.setConstant(n + 1, req_.max_omega);
  x_lo(n) = 0.1;
  x_hi(n) = req_.max_final_time;
  // The terminal pose, then the contact's place along the face (2 per segment) within the face
  // less face_margin at both ends: a plan may not roll the contact off the face.
  const double limit = faceExtent(body_, faceOf(body_)).first - opt_.face_margin;
  g_lo.setConstant(numConstraints(), -limit);
  g_hi.setConstant(numConstraints(), limit);
  g_lo.head<3>().setZero();
  g_hi.head<3>().setZero();
}

double RollingPushProblem::objective(const Eigen::VectorXd& x) const { return x(req_.segments); }

Eigen::VectorXd RollingPushProblem::objectiveGradient(const Eigen::VectorXd& x) const {
  Eigen::VectorXd g = Eigen::VectorXd::Zero(x.size());
  g(req_.segments) = 1.0;
  return g;
}

Eigen::Matrix<double, 9, 1> RollingPushProblem::initialState() const {
  // The robot at the origin heading +x, the face square to it and the contact on its centre line
  // (ContactDynamics::rolledStart(0, v)), then moved rigidly so that the box is at the start pose.
  ContactParams cp;
  cp.pusher_radius = req_.robot_radius;
  const ContactState rolled = ContactDynamics(body_, cp).rolledStart(0.0, req_.speed);
  const double turn = req_.start.z() - rolled(si::kTheta);
  const Eigen::Matrix2d R = ce::rotation<double>(turn);
  const Eigen::Vector2d shift = req_.start.head<2>() - R * rolled.head<2>();
  Eigen::Matrix<double, 9, 1> s;
  s.head<2>() = req_.start.head<2>();
  s(si::kTheta) = req_.start.z();
  s.segment<2>(si::kVx) = R * rolled.segment<2>(si::kVx);
  s(si::kOmega) = 0.0;
  s.segment<2>(si::kPx) = shift;  // the robot was at the origin
  s(si::kGamma) = turn;
  return s;
}

namespace {

template <int D>
void simulateWith(const Body& body, const RollingPlanRequest& req, const RollingPlannerOptions& opt,
                  int steps, const Eigen::Matrix<double, 9, 1>& s0, const Eigen::VectorXd& x,
                  Eigen::VectorXd* g, Eigen::MatrixXd* jacobian, std::vector<Eigen::Vector4d>* path,
                  std::vector<Eigen::Vector4d>* robot_path) {
  using AD = ADn<D>;
  using Der = Eigen::Matrix<double, D, 1>;
  const int n = req.segments, nv = n + 1;
  const ce::Face face = faceOf(body);
  const double r = req.robot_radius, k = opt.stabilisation, v = req.speed;
  std::vector<AD> u(static_cast<size_t>(nv));
  for (int i = 0; i < nv; ++i) u[static_cast<size_t>(i)] = AD(x(i), Der::Unit(i));
  const AD h = u[static_cast<size_t>(n)] / double(n * steps);
  State<AD> s;
  for (int i = 0; i < 9; ++i) s(i) = AD(s0(i), Der::Zero());
  auto record = [&](double t) {
    if (path) path->emplace_back(t, s(si::kX).value(), s(si::kY).value(), s(si::kTheta).value());
    if (robot_path)
      robot_path->emplace_back(t, s(si::kPx).value(), s(si::kPy).value(), s(si::kGamma).value());
  };
  record(0.0);
  // The contact's place along the face, relative to its middle, at the middle and the end of
  // every segment.
  const double mid = faceExtent(body, face).second;
  std::vector<AD> along;
  auto sampleContact = [&]() {
    const ce::Mat2<AD> R = ce::rotation<AD>(s(si::kTheta));
    const ce::Vec2<AD> rel(s(si::kPx) - s(si::kX), s(si::kPy) - s(si::kY));
    along.push_back(AD(face.t_b.template cast<AD>().dot(R.transpose() * rel) - mid));
  };
  double t = 0.0;
  for (int seg = 0; seg < n; ++seg) {
    const AD& w = u[static_cast<size_t>(seg)];
    for (int j = 0; j < steps; ++j) {
      if (j == steps / 2) sampleContact();
      const State<AD> k1 = rate<AD>(body, face, r, k, s, v, w);
      const State<AD> k2 = rate<AD>(body, face, r, k, State<AD>(s + 0.5 * h * k1), v, w);
      const State<AD> k3 = rate<AD>(body, face, r, k, State<AD>(s + 0.5 * h * k2), v, w);
      const State<AD> k4 = rate<AD>(body, face, r, k, State<AD>(s + h * k3), v, w);
      s += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
      t += h.value();
      if (path || robot_path) record(t);
    }
    sampleContact();
  }
  const int m = 3 + static_cast<int>(along.size());
  g->resize(m);
  if (jacobian) jacobian->resize(m, nv);
  const int rows[3] = {si::kX, si::kY, si::kTheta};
  for (int i = 0; i < m; ++i) {
    const AD& q = i < 3 ? s(rows[i]) : along[static_cast<size_t>(i - 3)];
    (*g)(i) = q.value() - (i < 3 ? req.goal(i) : 0.0);
    if (jacobian) jacobian->row(i) = q.derivatives().head(nv).transpose();
  }
}

}  // namespace

void RollingPushProblem::evaluate(const Eigen::VectorXd& x, Eigen::VectorXd* g,
                                  Eigen::MatrixXd* jacobian, std::vector<Eigen::Vector4d>* path,
                                  std::vector<Eigen::Vector4d>* robot_path) const {
  const int nv = req_.segments + 1;
  const Eigen::Matrix<double, 9, 1> s0 = initialState();
  if (nv <= 8) {
    simulateWith<8>(body_, req_, opt_, steps_, s0, x, g, jacobian, path, robot_path);
  } else if (nv <= 16) {
    simulateWith<16>(body_, req_, opt_, steps_, s0, x, g, jacobian, path, robot_path);
  } else {
    simulateWith<32>(body_, req_, opt_, steps_, s0, x, g, jacobian, path, robot_path);
  }
}

void RollingPushProblem::simulate(const Eigen::VectorXd& x, Eigen::Vector3d* pose,
                                  std::vector<Eigen::Vector4d>* path,
                                  std::vector<Eigen::Vector4d>* robot_path) const {
  Eigen::VectorXd g;
  evaluate(x, &g, nullptr, path, robot_path);
  *pose = g.head<3>() + req_.goal;
}

Eigen::VectorXd RollingPushProblem::constraints(const Eigen::VectorXd& x) const {
  Eigen::VectorXd g;
  evaluate(x, &g, nullptr);
  return g;
}

Eigen::MatrixXd RollingPushProblem::constraintJacobian(const Eigen::VectorXd& x) const {
  Eigen::VectorXd g;
  Eigen::MatrixXd jac;
  evaluate(x, &g, &jac);
  return jac;
}

bool RollingPushProblem::contactWithinFace(const Eigen::VectorXd& x) const {
  Eigen::VectorXd g, lo, hi, xl, xh;
  evaluate(x, &g, nullptr);
  bounds(xl, xh, lo, hi);
  return ((g.tail(g.size() - 3) - lo.tail(g.size() - 3)).array() >= -1e-6).all() &&
         ((hi.tail(g.size() - 3) - g.tail(g.size() - 3)).array() >= -1e-6).all();
}

RollingPlanResult planRolling(const Body& body, const RollingPlanRequest& request,
                              const RollingPlannerOptions& options) {
  RollingPlanResult best;
  if (const std::string e = request.validate(); !e.empty()) {
    best.message = "invalid request: " + e;
    return best;
  }
  if (!body.contactFaceNormal()) {
    best.message = "invalid request: the contact must be on a face";
    return best;
  }
  if (options.start_turns.empty() || !(options.rk4_step > 0.0) || !(options.stabilisation > 0.0)) {
    best.message = "invalid options: need start turns, rk4_step > 0 and stabilisation > 0";
    return best;
  }
  const auto t0 = std::chrono::steady_clock::now();
  const double distance = (request.goal.head<2>() - request.start.head<2>()).norm();
  const double tf0 =
      std::min(request.max_final_time, std::max(1.0, 1.2 * distance / request.speed));
  const int steps =
      std::max(1, static_cast<int>(std::ceil(tf0 / request.segments / options.rk4_step)));
  const RollingPushProblem problem(body, request, options, steps);
  const int n = request.segments;
  std::string last = "no start converged";
  for (const double turn : options.start_turns) {
    Eigen::VectorXd x0 = Eigen::VectorXd::Constant(n + 1, turn * request.max_omega);
    x0(n) = tf0;
    const NlpSolution sol = solveWithIpopt(problem, x0, options.ipopt);
    best.iterations += sol.iterations;
    Eigen::Vector3d pose;
    problem.simulate(sol.x, &pose);
    const Eigen::Vector3d error = pose - request.goal;
    const bool reached = error.head<2>().norm() <= 1e-3 && std::abs(error.z()) <= 1e-3 &&
                         problem.contactWithinFace(sol.x);
    if (!reached) {
      std::ostringstream s;
      s << "start " << turn << ": " << sol.status << ", terminal error " << error.transpose();
      last = s.str();
      continue;
    }
    if (best.success && sol.x(n) >= best.final_time) continue;
    best.success = true;
    best.final_time = sol.x(n);
    best.omegas.assign(sol.x.data(), sol.x.data() + n);
    best.terminal_error = error;
  }
  if (best.success) {
    Eigen::VectorXd x(n + 1);
    for (int i = 0; i < n; ++i) x(i) = best.omegas[static_cast<size_t>(i)];
    x(n) = best.final_time;
    Eigen::Vector3d pose;
    problem.simulate(x, &pose, &best.path, &best.robot_path);
    best.message = "solved";
  } else {
    best.message = "goal not reached: " + last;
  }
  best.solve_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return best;
}

}  // namespace point_push
