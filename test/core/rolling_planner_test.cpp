// The curved-fence planning variant (planning/rolling_problem.h, thesis Sec. 3.3.2,
// Figs. 3.9-3.11): the robot's angular velocity, piecewise constant, over the rolling-contact
// model.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "point_push/mechanics/contact_dynamics.h"
#include "point_push/planning/rolling_problem.h"

namespace point_push {
namespace {

const Body kBox = Body::thesisBox();

double minY(const RollingPlanResult& p) {
  double y = 0.0;
  for (const auto& s : p.path) y = std::min(y, s(2));
  return y;
}

// The plan replayed in the reference simulator (ContactDynamics: adaptive DOPRI5, impulses at the
// segment boundaries, stabilisation 200/s, perfectly rough contact): the box's final pose. A jump
// of omega at a boundary may part the contact for an instant (a 0.5 m robot's surface jumps by
// r dOmega along the face); the box then slides free and is caught again (end_on_separation off).
Eigen::Vector3d replay(const RollingPlanRequest& q, const RollingPlanResult& p,
                       std::string* end_reason) {
  ContactParams cp;
  cp.pusher_radius = q.robot_radius;
  const ContactDynamics model(kBox, cp);
  std::vector<DriveSegment> drive;
  for (double w : p.omegas) drive.push_back({p.final_time / p.omegas.size(), q.speed, w});
  // The planner's start (box at the origin) is ContactDynamics::rolledStart(0, v) moved rigidly;
  // rolledStart itself has the box ahead of the robot at the origin: compare displacements.
  const ContactState s0 = model.rolledStart(0.0, q.speed);
  const ContactResult r =
      model.simulate(drivePush(drive), s0, 0.0, p.final_time, 0.01, false, driveBreakpoints(drive));
  *end_reason = r.end_reason;
  const ContactState& s = r.samples.back().state;
  const double c = std::cos(-s0(2)), sn = std::sin(-s0(2));
  const Eigen::Vector2d d = s.head<2>() - s0.head<2>();
  return {c * d.x() - sn * d.y(), sn * d.x() + c * d.y(), s(2) - s0(2)};
}

// Every constraint derivative against central differences (step 1e-6; the simulation is smooth in
// x for a fixed number of steps): agreement to 1e-5 relative to the largest entry, at a straight
// and a turning input.
TEST(RollingPlanner, JacobianMatchesFiniteDifferences) {
  RollingPlanRequest q;
  const RollingPushProblem problem(kBox, q, RollingPlannerOptions{}, 50);
  for (const double w : {0.0, 0.08}) {
    Eigen::VectorXd x = Eigen::VectorXd::LinSpaced(7, w, -w);
    x(6) = 11.0;
    const Eigen::MatrixXd J = problem.constraintJacobian(x);
    Eigen::MatrixXd F(J.rows(), 7);
    for (int i = 0; i < 7; ++i) {
      Eigen::VectorXd a = x, b = x;
      a(i) += 1e-6, b(i) -= 1e-6;
      F.col(i) = (problem.constraints(a) - problem.constraints(b)) / 2e-6;
    }
    EXPECT_LE((J - F).cwiseAbs().maxCoeff(), 1e-5 * F.cwiseAbs().maxCoeff()) << "w " << w << "\n"
                                                                             << J << "\n"
                                                                             << F;
  }
  Eigen::VectorXd x = Eigen::VectorXd::Zero(7);
  x(6) = 11.0;
  EXPECT_EQ(problem.objective(x), 11.0);
  EXPECT_EQ(problem.objectiveGradient(x), (Eigen::VectorXd(7) << 0, 0, 0, 0, 0, 0, 1).finished());
}

// A known optimum: a goal straight ahead is reached fastest by pushing straight (omega = 0): the
// box moves with the robot at v, so t_f = 1 m / 0.1 m/s = 10 s.
TEST(RollingPlanner, StraightGoalIsPushedStraight) {
  RollingPlanRequest q;
  q.goal = {1.0, 0.0, 0.0};
  RollingPlannerOptions o;
  o.start_turns = {0.0};
  const RollingPlanResult p = planRolling(kBox, q, o);
  ASSERT_TRUE(p.success) << p.message;
  EXPECT_NEAR(p.final_time, 10.0, 1e-3);
  for (double w : p.omegas) EXPECT_NEAR(w, 0.0, 1e-3);
}

// Thesis Fig. 3.9 (50 mm robot, goal [1, 0.3, 0], N = 6, 0.1 m/s): the optimal plan first turns the
// robot away from the goal (omega_1 < 0) and the box moves away from the goal's side (y < 0)
// before it is turned towards it. Fig. 3.10 (e)-(f): with a 500 mm robot it no longer does.
TEST(RollingPlanner, ThesisCurvedFenceShapes) {
  for (const double r : {0.05, 0.5}) {
    RollingPlanRequest q;
    q.robot_radius = r;
    const RollingPlanResult p = planRolling(kBox, q);
    ASSERT_TRUE(p.success) << "r " << r << ": " << p.message;
    EXPECT_LE(p.terminal_error.head<2>().norm(), 1e-3);
    EXPECT_LE(std::abs(p.terminal_error.z()), 1e-3);
    std::printf("r %.2f: t_f %.3f s, omega", r, p.final_time);
    for (double w : p.omegas) std::printf(" %.3f", w);
    std::printf(", min y %.3f m, %d iterations, %.0f ms\n", minY(p), p.iterations, p.solve_ms);
    if (r < 0.1) {
      EXPECT_LT(p.omegas.front(), 0.0);
      EXPECT_LT(minY(p), -0.02);
    } else {
      EXPECT_GT(p.omegas.front(), 0.0);
      EXPECT_GE(minY(p), -1e-3);
    }
    // The plan holds in the reference simulator (impulses at the segment boundaries instead of
    // the planner's 20/s stabilisation): within 2 cm and 0.02 rad (measured: 1 mm / 3 mm), the
    // contact never running off the face.
    std::string end;
    const Eigen::Vector3d pose = replay(q, p, &end);
    EXPECT_EQ(end, "");
    std::printf("  replayed: (%.4f, %.4f, %.4f)\n", pose.x(), pose.y(), pose.z());
    EXPECT_LE((pose.head<2>() - q.goal.head<2>()).norm(), 0.02);
    EXPECT_LE(std::abs(pose.z() - q.goal.z()), 0.02);
  }
}

TEST(RollingPlanner, BadRequestsAreRefused) {
  RollingPlanRequest q;
  q.segments = 0;
  EXPECT_NE(planRolling(kBox, q).message.find("segments"), std::string::npos);
  q = RollingPlanRequest{};
  q.speed = -0.1;
  EXPECT_NE(planRolling(kBox, q).message.find("speed"), std::string::npos);
  q = RollingPlanRequest{};
  q.robot_radius = 0.0;
  EXPECT_NE(planRolling(kBox, q).message.find("robot_radius"), std::string::npos);
  q = RollingPlanRequest{};
  q.goal.x() = std::nan("");
  EXPECT_FALSE(planRolling(kBox, q).success);
}

}  // namespace
}  // namespace point_push
