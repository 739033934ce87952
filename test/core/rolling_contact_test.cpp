// The rolling-contact model: a round robot pushing a box face (thesis Sec. 2.3, 2.5, 2.6, App. C),
// through ContactDynamics with a driven robot and StableRegions' straight pushes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "point_push/mechanics/contact_dynamics.h"
#include "point_push/mechanics/fence_stability.h"
#include "point_push/mechanics/stable_regions.h"

using namespace point_push;
namespace si = point_push::state_index;

namespace {

Body defaultBody() {
  return Body::fromYamlFile(std::string(POINT_PUSH_SOURCE_DIR) + "/config/box.yaml");
}

double kineticEnergy(const Body& b, const ContactState& s) {
  return 0.5 * b.mass() * s.segment<2>(si::kVx).squaredNorm() +
         0.5 * b.inertia() * s(si::kOmega) * s(si::kOmega);
}

ContactParams robot(double radius, double mu_c = std::numeric_limits<double>::infinity()) {
  ContactParams p;
  p.pusher_radius = radius;
  p.contact_friction = mu_c;
  return p;
}

}  // namespace

// While rolling, the robot's surface does not slip over the face: the slip residual stays at the
// integrator's level (1e-6 m/s against 0.3 m/s pushing: tolerance 1e-8 relative plus Baumgarte
// stabilisation), and the kinetic energy changes by exactly the robot's work plus the support
// friction's (1e-6 of the robot's work: both are integrated with the state at 1e-8 relative).
TEST(RollingContact, NoSlipResidualAndEnergyBalance) {
  const Body b = defaultBody();
  const ContactDynamics dyn(b, robot(0.25));
  const ContactState s0 = dyn.rolledStart(0.3, 0.3);
  const ContactResult r = dyn.simulate(drivePush({{10.0, 0.3, 0.0}}), s0, 0.0, 10.0, 0.01, true);
  ASSERT_TRUE(r.end_reason.empty()) << r.end_reason;
  double max_turn = 0.0;
  for (const auto& s : r.samples) {
    ASSERT_EQ(s.mode, ContactMode::Stick);
    EXPECT_LT(std::abs(s.slip), 1e-6);
    EXPECT_LT(std::abs(s.gap), 1e-6);
    const double work = s.state(si::kPusherWork) + s.state(si::kSupportWork);
    EXPECT_NEAR(kineticEnergy(b, s.state) - kineticEnergy(b, s0), work,
                1e-6 * std::abs(s.state(si::kPusherWork)) + 1e-12);
    max_turn = std::max(max_turn, std::abs(s.state(si::kTheta) - s0(si::kTheta)));
  }
  EXPECT_GT(max_turn, 0.25);  // it did roll back from the 0.3 rad disturbance
  EXPECT_GT(r.samples.back().state(si::kPusherWork), 0.0);
  EXPECT_LT(r.samples.back().state(si::kSupportWork), 0.0);
}

// A robot smaller than the friction centre's distance (0.125 < 0.15 m) cannot hold the box: from a
// small disturbance it rolls away. With mu_c = 0.3 the contact must start to slide exactly when the
// force leaves the cone: while sticking |lambda_t| <= mu_c lambda_n, while sliding it is on the
// edge (1e-9 relative: an equation of the solve), and just before the first slide the ratio is
// within 2 % of mu_c (1 ms samples; the ratio changes by far less than that per millisecond).
TEST(RollingContact, SlidesExactlyWhereTheForceLeavesTheCone) {
  const Body b = defaultBody();
  const double mu_c = 0.3;
  const ContactDynamics dyn(b, robot(0.125, mu_c));
  const ContactResult r = dyn.simulate(drivePush({{30.0, 0.2, 0.0}}), dyn.rolledStart(0.05, 0.2),
                                       0.0, 30.0, 0.001, true);
  int first_slide = -1;
  for (size_t i = 0; i < r.samples.size(); ++i) {
    const auto& s = r.samples[i];
    if (s.mode == ContactMode::Separated) continue;
    ASSERT_GE(s.normal_force, 0.0);
    const double ratio = std::abs(s.tangential_force) / s.normal_force;
    if (s.mode == ContactMode::Stick) {
      EXPECT_LE(ratio, mu_c * (1 + 1e-9)) << "t " << s.t;
    } else {
      EXPECT_NEAR(ratio, mu_c, 1e-9) << "t " << s.t;
      if (first_slide < 0) first_slide = static_cast<int>(i);
    }
  }
  ASSERT_GT(first_slide, 0) << "the contact never slid; end: " << r.end_reason;
  const auto& before = r.samples[first_slide - 1];
  EXPECT_EQ(before.mode, ContactMode::Stick);
  EXPECT_NEAR(std::abs(before.tangential_force) / before.normal_force, mu_c, 0.02 * mu_c);
}

// A turning robot (piecewise-constant v, omega): its heading integrates omega exactly, the jump in
// its surface velocity at the breakpoint is taken as an impulse, and a stably held box (0.3 m
// robot, friction centre 0.15 m from the face) follows it round the turn in contact.
TEST(RollingContact, TurningRobotCarriesTheBox) {
  const Body b = defaultBody();
  const ContactDynamics dyn(b, robot(0.3));
  const std::vector<DriveSegment> drive = {{2.0, 0.2, 0.0}, {5.0, 0.2, 0.1}, {5.0, 0.2, 0.0}};
  const ContactResult r = dyn.simulate(drivePush(drive), dyn.rolledStart(0.0, 0.2), 0.0, 12.0, 0.01,
                                       true, driveBreakpoints(drive));
  ASSERT_TRUE(r.end_reason.empty()) << r.end_reason;
  const ContactState& end = r.samples.back().state;
  EXPECT_NEAR(end(si::kGamma), 0.5, 1e-9);
  // The box lags while the robot turns and catches up after: within 0.1 rad of facing it squarely.
  EXPECT_NEAR(std::remainder(end(si::kTheta) - dyn.squareHeading() - end(si::kGamma), 2 * M_PI),
              0.0, 0.1);
}

// Pushed slowly (0.05 m/s: quasi-static), the dynamic model settles where the alpha(rho) analysis
// of a flat face (Eq. 2.32) puts the stable equilibrium: a 0.3 m robot pushing the default box off
// the middle of its -x face (n_fc = 0.15 m, t_fc = -offset). Within 0.01 rad: what is left of the
// transient after 4 m plus the small inertial effects at 0.05 m/s.
TEST(RollingContact, SettlesAtTheEquilibriumTheAnalysisPredicts) {
  const Body b = defaultBody();
  PushTrialParams p;
  p.pusher_radius = 0.3;
  p.speed = 0.05;
  p.distance = 4.0;
  for (double offset : {-0.05, 0.03, 0.06}) {
    SCOPED_TRACE(offset);
    // The face's tangent D n_in = +y in the body frame, so the friction centre is -offset along it.
    const auto eq = findFenceEquilibria(FenceGeometry::flatFace(0.3, 0.15, -offset), -1.2, 1.2);
    const auto stable =
        std::find_if(eq.begin(), eq.end(), [](const FenceEquilibrium& e) { return e.stable; });
    ASSERT_NE(stable, eq.end());
    ASSERT_GT(std::abs(stable->at), 0.1);  // a real rotation to predict
    const PushTrial t = straightPushTrial(b.withContact({-0.15, offset}), p, 0.0);
    ASSERT_TRUE(t.end_reason.empty()) << t.end_reason;
    EXPECT_TRUE(t.settled);
    EXPECT_NEAR(t.rho.back().y(), stable->at, 0.01);
  }
}

// Past the unstable equilibrium that bounds a stable region the object is lost; just inside it, it
// comes back (Sec. 2.3, Fig. 2.11: r_pc = 0.5 m, n_fc = 0.3 m, region of 0 up to +-1.05 rad). The
// face must be long enough for the contact to roll 0.5 m: a 0.6 m x 1.2 m table pushed on its long
// side. 0.05 rad either side of the predicted boundary, pushed at 0.05 m/s (quasi-static).
TEST(RollingContact, LeavesTheRegionPastTheUnstableEquilibrium) {
  std::vector<SupportSpec> s;
  for (const auto& c : {Eigen::Vector2d(0.3, 0.6), Eigen::Vector2d(-0.3, 0.6),
                        Eigen::Vector2d(-0.3, -0.6), Eigen::Vector2d(0.3, -0.6)})
    s.push_back({c, 0.3, {}});
  const Body table(2.0, 0.3, {0.6, 1.2}, {-0.3, 0.0}, s);
  const auto eq = findFenceEquilibria(FenceGeometry::flatFace(0.5, 0.3, 0.0), -1.4, 1.4);
  const auto zero = std::find_if(eq.begin(), eq.end(),
                                 [](const FenceEquilibrium& e) { return std::abs(e.at) < 1e-9; });
  ASSERT_NE(zero, eq.end());
  ASSERT_TRUE(zero->stable && zero->region);
  PushTrialParams p;
  p.pusher_radius = 0.5;
  p.speed = 0.05;
  p.distance = 8.0;
  for (double edge : {zero->region->lo, zero->region->hi}) {
    SCOPED_TRACE(edge);
    ASSERT_GT(std::abs(edge), 1.0);
    const double inside = edge - std::copysign(0.05, edge),
                 outside = edge + std::copysign(0.05, edge);
    const PushTrial back = straightPushTrial(table, p, inside);
    EXPECT_TRUE(back.end_reason.empty()) << back.end_reason;
    EXPECT_LT(std::abs(back.rho.back().y()), 0.5 * std::abs(inside));
    const PushTrial lost = straightPushTrial(table, p, outside);
    EXPECT_FALSE(lost.end_reason.empty());
    EXPECT_GT(std::abs(lost.rho.back().y()), std::abs(outside));
  }
}

// The Fig. 2.32-like study (Sec. 2.6): a Turtlebot (0.165 m) pushing 2 m at 0.1 m/s recovers from
// 0.15 and 0.3 rad disturbances when the friction centre is 50, 100 or 150 mm from the contact
// (closer than the robot radius), and diverges at 200 mm. Recovery: the final |rho| is below the
// initial one; divergence: above it, or the box is lost.
TEST(RollingContact, TurtlebotStudyStableBelowTheRobotRadius) {
  PushTrialParams p;
  p.pusher_radius = 0.165;
  p.speed = 0.1;
  p.distance = 2.0;
  for (double d : {0.05, 0.10, 0.15, 0.20})
    for (double delta : {0.15, 0.3}) {
      SCOPED_TRACE(testing::Message() << "fc " << d << " m, disturbance " << delta);
      const PushTrial t = straightPushTrial(Body::thesisBox({d - 0.15, 0.0}), p, delta);
      const double end = std::abs(t.rho.back().y());
      if (d < 0.165) {
        EXPECT_TRUE(t.end_reason.empty()) << t.end_reason;
        EXPECT_LT(end, delta);
      } else {
        EXPECT_TRUE(!t.end_reason.empty() || end > delta) << end;
      }
    }
}

// Stable-region maps (Sec. 2.5, Fig. 2.28): for the default box (friction centre in the middle,
// 0.15 m from every face) a 0.125 m robot has no stable point, a 0.25 m robot is stable in the
// middle of every face and not next to the corners.
TEST(StableRegions, MapFollowsTheRobotRadius) {
  const Body b = defaultBody();
  StableMapParams params;
  params.points_per_side = 5;
  params.disturbances = {0.05, 0.1};
  params.trial.pusher_radius = 0.125;
  for (const auto& p : stableRegionMap(b, params)) EXPECT_FALSE(p.stable) << p.contact.transpose();
  params.trial.pusher_radius = 0.25;
  const auto map = stableRegionMap(b, params);
  ASSERT_EQ(map.size(), 20u);
  for (int f = 0; f < 4; ++f) {
    EXPECT_TRUE(map[5 * f + 2].stable) << "middle of face " << f;
    EXPECT_GT(map[5 * f + 2].tolerance, 0.05);
    EXPECT_FALSE(map[5 * f].stable) << "corner end of face " << f;
    EXPECT_FALSE(map[5 * f + 4].stable) << "corner end of face " << f;
  }
}

// Integration with 10 ms steps (the maps' setting) gives the same trial as 1 ms steps: final
// rolling angle within 1e-6 rad (the error control holds the local error at 1e-8 relative either
// way).
TEST(StableRegions, CoarseStepsAgreeWithFineSteps) {
  const Body b = defaultBody();
  PushTrialParams coarse;
  coarse.pusher_radius = 0.2;
  PushTrialParams fine = coarse;
  fine.max_step = 1e-3;
  const double a = straightPushTrial(b, coarse, 0.2).rho.back().y();
  const double c = straightPushTrial(b, fine, 0.2).rho.back().y();
  EXPECT_NEAR(a, c, 1e-6);
}
