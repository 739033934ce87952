// The time-optimal pushing planner (thesis ch. 3): exact derivatives, the Ipopt adapter on a known
// optimum, and the thesis's own cases (Sec. 3.3.1, Table 3.1).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "point_push/planning/push_planner.h"
#include "point_push/planning/push_problem.h"

using namespace point_push;

namespace {

Body defaultBody() {
  return Body::fromYamlFile(std::string(POINT_PUSH_SOURCE_DIR) + "/config/box.yaml");
}

PlanRequest thesisRequest(const Eigen::Vector3d& goal, int segments, double max_angle = 0.45) {
  PlanRequest r;
  r.start = Eigen::Vector3d::Zero();
  r.goal = goal;
  r.task.speed = 0.1;
  r.task.segments = segments;
  r.task.max_angle = max_angle;
  return r;
}

// Central differences of a vector function of z. Step 1e-7: the shooting map has steep stretches
// (psi(phi) bends sharply where the pushing line crosses a support, smoothed only by the friction
// regularisation), where the truncation error (h^2 / 6 times the third derivative) reaches 1e-3
// relative at h = 1e-6 and shrinks as h^2 (checked: 1e-5 at h = 1e-7); rounding stays near
// 1e-16 / 1e-7 = 1e-9.
template <class F>
Eigen::MatrixXd finiteDifferences(const F& f, const Eigen::VectorXd& z, int rows) {
  Eigen::MatrixXd J(rows, z.size());
  const double h = 1e-7;
  for (int j = 0; j < z.size(); ++j) {
    Eigen::VectorXd zp = z, zm = z;
    zp(j) += h, zm(j) -= h;
    J.col(j) = (f(zp) - f(zm)) / (2 * h);
  }
  return J;
}

// A tiny NLP with a known answer: min x0 + x1 s.t. x0^2 + x1^2 = 2 -> (-1, -1).
class CircleProblem : public NlpProblem {
 public:
  int numVariables() const override { return 2; }
  int numConstraints() const override { return 1; }
  void bounds(Eigen::VectorXd& xl, Eigen::VectorXd& xu, Eigen::VectorXd& gl,
              Eigen::VectorXd& gu) const override {
    xl = Eigen::Vector2d::Constant(-10), xu = Eigen::Vector2d::Constant(10);
    gl = gu = Eigen::VectorXd::Constant(1, 2.0);
  }
  double objective(const Eigen::VectorXd& x) const override { return x.sum(); }
  Eigen::VectorXd objectiveGradient(const Eigen::VectorXd&) const override {
    return Eigen::Vector2d(1, 1);
  }
  Eigen::VectorXd constraints(const Eigen::VectorXd& x) const override {
    return Eigen::VectorXd::Constant(1, x.squaredNorm());
  }
  Eigen::MatrixXd constraintJacobian(const Eigen::VectorXd& x) const override {
    return 2 * x.transpose();
  }
};

}  // namespace

// Ipopt behind our interface, end to end on a known optimum (1e-6: Ipopt's tol 1e-8).
TEST(IpoptSolver, SolvesAProblemWithAKnownOptimum) {
  const NlpSolution s =
      solveWithIpopt(CircleProblem(), Eigen::Vector2d(0.5, -0.2), IpoptSettings());
  ASSERT_TRUE(s.converged) << s.status;
  EXPECT_NEAR(s.x(0), -1.0, 1e-6);
  EXPECT_NEAR(s.x(1), -1.0, 1e-6);
  EXPECT_GT(s.iterations, 0);
}

// The sensitivities are the exact derivative of the RK4 map: they match finite differences of
// the same map to 1e-4 of the largest entry (the differences' own error at the steepest points is
// 1e-5), at random points (fixed seed).
TEST(PushShooting, JacobianMatchesFiniteDifferences) {
  const PointContactModel model(defaultBody());
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-0.45, 0.45), time(8.0, 16.0);
  for (int segments : {1, 3, 6}) {
    const PlanRequest r = thesisRequest({1.0, 0.3, 0.0}, segments);
    const PushShooting s(model, r, 40);
    for (int trial = 0; trial < 3; ++trial) {
      Eigen::VectorXd z(segments + 1);
      for (int k = 0; k < segments; ++k) z(k) = angle(rng);
      z(segments) = time(rng);
      Eigen::MatrixXd J;
      s.terminalError(z, &J);
      const Eigen::MatrixXd fd = finiteDifferences(
          [&](const Eigen::VectorXd& x) { return Eigen::VectorXd(s.terminalError(x)); }, z, 3);
      EXPECT_LT((J - fd).cwiseAbs().maxCoeff(), 1e-4 * fd.cwiseAbs().maxCoeff()) << "J\n"
                                                                                 << J << "\nfd\n"
                                                                                 << fd;
      // And the problems built on it: the constraint Jacobian and the closest-approach gradient.
      const TimeOptimalPushProblem p(s, 1.0, 100.0);
      EXPECT_EQ(p.constraintJacobian(z), J);  // the same map, the same numbers
      EXPECT_EQ(p.objectiveGradient(z), (Eigen::VectorXd::Unit(segments + 1, segments)));
      const ClosestApproachProblem c(s, 1.0, 100.0);
      const Eigen::MatrixXd g = finiteDifferences(
          [&](const Eigen::VectorXd& x) { return Eigen::VectorXd::Constant(1, c.objective(x)); }, z,
          1);
      EXPECT_LT((c.objectiveGradient(z).transpose() - g).cwiseAbs().maxCoeff(),
                1e-4 * (1e-3 + g.cwiseAbs().maxCoeff()));
    }
  }
}

// Pushing straight 1 m at 0.1 m/s is feasible in exactly 10 s: the optimum can be no slower, and
// the plan must reach the goal.
TEST(PushPlanner, StraightAheadIsNoSlowerThanPushingStraight) {
  const PushPlanner planner(defaultBody());
  const PlanResult p = planner.plan(thesisRequest({1.0, 0.0, 0.0}, 4));
  ASSERT_TRUE(p.success) << p.message;
  EXPECT_LE(p.final_time, 10.0 * (1 + 1e-6));
  EXPECT_LT(p.terminal_error.head<2>().norm(), 1e-3);
}

// Table 3.1: goal [1, 0.3, 0] from the origin at 0.1 m/s, contact at the face centre, |phi| <=
// 0.45, N = 2..18, from the default guesses: reached within 1 mm and 1 mrad, and the thesis's input
// shape — negative first (turn towards +y), positive last (turn back to theta = 0).
TEST(PushPlanner, ThesisSymmetricGoalForEveryN) {
  const PushPlanner planner(defaultBody());
  for (int n = 2; n <= 18; ++n) {
    SCOPED_TRACE(n);
    const PlanResult p = planner.plan(thesisRequest({1.0, 0.3, 0.0}, n));
    ASSERT_TRUE(p.success) << p.message;
    EXPECT_LE(p.terminal_error.head<2>().norm(), 1e-3);
    EXPECT_LE(std::abs(p.terminal_error(2)), 1e-3);
    EXPECT_LT(p.angles.front(), 0.0);
    EXPECT_GT(p.angles.back(), 0.0);
    for (double a : p.angles) EXPECT_LE(std::abs(a), 0.45 + 1e-9);
    // The predicted path ends at the goal.
    EXPECT_LT((p.path.back().segment<3>(1) - Eigen::Vector3d(1.0, 0.3, 0.0)).head<2>().norm(),
              1e-3);
  }
}

// Goal [1, 0.1, -0.75] (Sec. 3.3.1). At |phi| <= 0.6 it is reached directly in about 11 s for
// N = 4..18, within 1 mm and 1 mrad. At |phi| <= 0.45 the object cannot turn tightly enough: the
// planner finds the goal only by a detour — an extra loop (heading on the circle) or a long
// wander (counting turns) — taking several times longer, and with the final time limited to twice
// the straight-line time (20 s) it reports the goal unreachable, with the closest pose it reached.
TEST(PushPlanner, ThesisAsymmetricGoalNeedsALargerAngle) {
  const Eigen::Vector3d goal(1.0, 0.1, -0.75);
  const PlanResult direct = PushPlanner(defaultBody()).plan(thesisRequest(goal, 6, 0.6));
  ASSERT_TRUE(direct.success) << direct.message;
  ASSERT_LT(direct.final_time, 12.0);
  PlannerOptions turns;
  turns.heading_on_circle = false;
  for (const PlannerOptions& o : {PlannerOptions(), turns}) {
    const PlanResult detour = PushPlanner(defaultBody(), o).plan(thesisRequest(goal, 6, 0.45));
    if (detour.success) {
      EXPECT_GT(detour.final_time, 3.0 * direct.final_time);
    }
  }
  PlannerOptions limited;
  limited.max_final_time = 20.0;
  const PushPlanner planner(defaultBody(), limited);
  const PlanResult no = planner.plan(thesisRequest(goal, 6, 0.45));
  EXPECT_FALSE(no.success);
  EXPECT_EQ(no.status, PlanStatus::kUnreachable);
  EXPECT_NE(no.message.find("closest pose"), std::string::npos) << no.message;
  EXPECT_GT(std::abs(no.terminal_error(2)), 0.01);  // really not there
  EXPECT_NEAR((no.final_pose - goal - no.terminal_error).norm(), 0.0, 1e-9);
  for (int n = 4; n <= 18; n += 2) {
    SCOPED_TRACE(n);
    const PlanResult p = planner.plan(thesisRequest(goal, n, 0.6));
    ASSERT_TRUE(p.success) << p.message;
    EXPECT_LE(p.terminal_error.head<2>().norm(), 1e-3);
    EXPECT_LE(std::abs(p.terminal_error(2)), 1e-3);
    EXPECT_NEAR(p.final_pose(2), goal(2), 1e-3);  // directly, no loop
  }
}

// No random start (16, fixed seed) finds a final time more than 0.5 % shorter than the default.
TEST(PushPlanner, NoRandomStartBeatsTheDefault) {
  const PlanRequest r = thesisRequest({1.0, 0.3, 0.0}, 6);
  const PlanResult best = PushPlanner(defaultBody()).plan(r);
  ASSERT_TRUE(best.success);
  std::mt19937 rng(2026);
  std::uniform_real_distribution<double> angle(-0.45, 0.45), time(10.0, 20.0);
  int solved = 0;
  for (int i = 0; i < 16; ++i) {
    PlanRequest w = r;
    for (int k = 0; k < 6; ++k) w.warm_start.push_back(angle(rng));
    w.warm_start.push_back(time(rng));
    const PlanResult p = PushPlanner(defaultBody()).plan(w);
    if (!p.success) continue;
    ++solved;
    EXPECT_GE(p.final_time, 0.995 * best.final_time) << "start " << i;
  }
  EXPECT_GT(solved, 4);  // enough of them converge for the comparison to mean something
}

// A warm start from the solution converges at once.
TEST(PushPlanner, WarmStartFromTheSolution) {
  const PlanRequest r = thesisRequest({1.0, 0.3, 0.0}, 6);
  const PlanResult cold = PushPlanner(defaultBody()).plan(r);
  ASSERT_TRUE(cold.success);
  PlanRequest w = r;
  w.warm_start = cold.angles;
  w.warm_start.push_back(cold.final_time);
  const PlanResult warm = PushPlanner(defaultBody()).plan(w);
  ASSERT_TRUE(warm.success);
  EXPECT_LT(warm.iterations, cold.iterations);
  EXPECT_NEAR(warm.final_time, cold.final_time, 1e-6 * cold.final_time);
}

TEST(PushPlanner, RefusesBadRequests) {
  const PushPlanner planner(defaultBody());
  auto expectInvalid = [&](PlanRequest r, const std::string& needle) {
    const PlanResult p = planner.plan(r);
    EXPECT_EQ(p.status, PlanStatus::kInvalidRequest);
    EXPECT_FALSE(p.success);
    EXPECT_NE(p.message.find(needle), std::string::npos) << p.message;
  };
  PlanRequest r = thesisRequest({1.0, 0.3, 0.0}, 6);
  r.goal(0) = std::nan("");
  expectInvalid(r, "goal");
  r = thesisRequest({1.0, 0.3, 0.0}, 0);
  expectInvalid(r, "segments");
  r = thesisRequest({1.0, 0.3, 0.0}, 6);
  r.task.speed = 0.0;
  expectInvalid(r, "speed");
  r = thesisRequest({1.0, 0.3, 0.0}, 6, 1.7);
  expectInvalid(r, "max_angle");
}

// The thesis's own method on the same model reaches the goal too, no faster than Ipopt's plan
// (the L1 penalty is exact; Nelder-Mead stops near, not beyond, the constrained optimum: within 1
// %).
TEST(PushPlanner, NelderMeadBaselineAgrees) {
  const PlanRequest r = thesisRequest({1.0, 0.3, 0.0}, 6);
  const PushPlanner planner(defaultBody());
  const PlanResult ip = planner.plan(r), nm = planner.planNelderMead(r);
  ASSERT_TRUE(ip.success);
  EXPECT_LT(nm.terminal_error.head<2>().norm(), 5e-3);
  EXPECT_GT(nm.final_time, 0.99 * ip.final_time);
}
