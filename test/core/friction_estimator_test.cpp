// The online estimate of one side's extra support friction (friction_estimator.h): the disturbance
// family itself, recovery of known excesses from poses the model produces, and its refusals.
#include "point_push/control/friction_estimator.h"

#include <gtest/gtest.h>

#include <cmath>

#include "point_push/mechanics/integrators.h"
#include "point_push/mechanics/point_contact_model.h"

using namespace point_push;

namespace {

// Feeds the estimator poses of the model of `truth` every 0.05 s for `duration` s while the
// pushing angle sweeps as a slow sine (the estimate must not rely on one angle); returns the
// estimator. The truth is integrated with 5 ms RK4 steps, the fit's own runs use 10 ms: the
// estimate is not the truth by construction.
SideFrictionEstimator observe(const Body& nominal, const Body& truth, double duration) {
  SideFrictionEstimator e(nominal, PushTask());
  const PointContactModel model(truth);
  PushState s(-0.9, 0.3, 0.2, 0.0);
  double phi = 0.0;
  for (int k = 0; k * 0.05 <= duration + 1e-9; ++k) {
    const double t = k * 0.05;
    e.add(t, s.head<3>(), phi);
    phi = 0.4 * std::sin(1.3 * t);
    auto f = [&](double, const PushState& y) { return model.derivative(y, 0.1, phi); };
    for (int i = 0; i < 10; ++i) s = rk4Step(f, t + i * 0.005, s, 0.005);
  }
  return e;
}

}  // namespace

// c > 0 scales the friction of the supports left of the centre of mass (y > 0) by 1 + c, c < 0
// those right of it by 1 - c; nothing else changes (exact arithmetic: 1e-15).
TEST(SideFriction, ScalesOneSide) {
  const Body box = Body::thesisBox();  // supports 0 and 1 at y = +0.15, 2 and 3 at y = -0.15
  const Body left = withSideFriction(box, 0.5), right = withSideFriction(box, -1.0),
             same = withSideFriction(box, 0.0);
  for (size_t i = 0; i < 4; ++i) {
    const double mu = box.supportSpecs()[i].mu;
    const bool is_left = box.supportSpecs()[i].position.y() > 0.0;
    EXPECT_NEAR(left.supportSpecs()[i].mu, is_left ? 1.5 * mu : mu, 1e-15);
    EXPECT_NEAR(right.supportSpecs()[i].mu, is_left ? mu : 2.0 * mu, 1e-15);
    EXPECT_NEAR(same.supportSpecs()[i].mu, mu, 1e-15);
  }
  EXPECT_DOUBLE_EQ(left.mass(), box.mass());
  EXPECT_THROW(withSideFriction(box, std::nan("")), ControlError);
}

// A known excess on either side is recovered from 1.5 s of poses to within 0.01 (the difference
// between the truth's and the fit's integration steps moves it by less than 1e-3; 0.01 is 1 % of
// friction, a fifth of the adaptive law's dead band), and the nominal body gives |c| < 0.01.
TEST(SideFrictionEstimator, RecoversAKnownExcess) {
  const Body box = Body::thesisBox();
  for (double c : {0.6, -0.4, 1.0, 0.0}) {
    const SideFrictionEstimator e = observe(box, withSideFriction(box, c), 1.5);
    EXPECT_NEAR(e.estimate(), c, 0.01) << "true excess " << c;
    EXPECT_LT(e.residual(), 1e-4) << "true excess " << c;  // [m]: the model explains the poses
  }
}

// The estimate follows a change within about one window: poses from a nominal body, then from a
// disturbed one (a new estimator window sees only the latter after 0.5 s).
TEST(SideFrictionEstimator, FollowsAChangeWithinItsWindow) {
  const Body box = Body::thesisBox();
  const Body heavy = withSideFriction(box, 0.8);
  SideFrictionEstimator e(box, PushTask());
  const PointContactModel calm(box), sticky(heavy);
  PushState s(-0.9, -0.7, 0.5, 0.0);
  double last_before = 1.0;
  for (int k = 0; k <= 60; ++k) {
    const double t = k * 0.05;
    e.add(t, s.head<3>(), 0.1);
    if (k == 29) last_before = e.estimate();
    const PointContactModel& m = t < 1.5 ? calm : sticky;
    auto f = [&](double, const PushState& y) { return m.derivative(y, 0.1, 0.1); };
    for (int i = 0; i < 10; ++i) s = rk4Step(f, t + i * 0.005, s, 0.005);
  }
  EXPECT_NEAR(last_before, 0.0, 0.01);   // before the change
  EXPECT_NEAR(e.estimate(), 0.8, 0.01);  // 1.5 s after it: the window holds only disturbed poses
}

// Until the window (0.5 s) is full there is no fit and the estimate is 0; bad input is refused.
TEST(SideFrictionEstimator, WaitsForItsWindowAndRefusesBadInput) {
  const Body box = Body::thesisBox();
  SideFrictionEstimator e(box, PushTask());
  for (int k = 0; k < 10; ++k)
    EXPECT_FALSE(e.add(0.05 * k, Eigen::Vector3d(0.005 * k, 0.0, 0.0), 0.0));
  EXPECT_EQ(e.estimate(), 0.0);
  EXPECT_THROW(e.add(0.3, Eigen::Vector3d::Zero(), 0.0), ControlError);  // time went back
  EXPECT_THROW(e.add(1.0, Eigen::Vector3d(std::nan(""), 0.0, 0.0), 0.0), ControlError);
  EXPECT_THROW(e.add(1.0, Eigen::Vector3d::Zero(), INFINITY), ControlError);
  SideFrictionEstimatorParams bad;
  bad.window = 0.01;
  EXPECT_THROW(SideFrictionEstimator(box, PushTask(), bad), ControlError);
  bad = SideFrictionEstimatorParams();
  bad.max_excess = -1.0;
  EXPECT_THROW(SideFrictionEstimator(box, PushTask(), bad), ControlError);
}
