// The planar fixed-contact model (Eq. 2.17, corrected) against MuJoCo's 3-D rigid-body physics of
// the same box on the same supports, pushed by a stiff PD pin (sim/pin_push_harness.h): the steady
// angular velocities agree within 3 % at the thesis's speeds (0.05-1.0 m/s) — the bound,
// covering MuJoCo's soft (compliant, regularised) contacts and the small load transfer between the
// supports that a centre of mass 1 cm above them causes, which the planar model does not have.
#include <gtest/gtest.h>

#include <cmath>

#include "point_push/mechanics/point_contact_model.h"
#include "point_push/mechanics/steady_state.h"
#include "point_push/sim/pin_push_harness.h"

using namespace point_push;

TEST(MujocoAgreement, SteadyAngularVelocityWithinThreePercent) {
  const Body box = Body::fromYamlFile(std::string(POINT_PUSH_SOURCE_DIR) + "/config/box.yaml");
  const PinPushHarness world(box);
  const PointContactModel model(box);
  for (double phi : {0.25, 0.5})
    for (double v : {0.05, 0.1, 0.25, 0.5, 1.0}) {
      SCOPED_TRACE(testing::Message() << "v " << v << " phi " << phi);
      const double expected = dynamicSteadyOmega(model, v, phi);
      ASSERT_GT(std::abs(expected), 0.02);  // a real rotation to compare
      // 4 s, or long enough to push 0.5 m, averaged over the last 40 %: the transient (Fig. 2.22)
      // is over in well under a second at these speeds.
      const double duration = std::max(4.0, 0.5 / v);
      const double measured = world.steadyOmega(v, phi, duration, 0.4 * duration);
      EXPECT_NEAR(measured, expected, 0.03 * std::abs(expected));
    }
}

// The comparison can fail: a body whose supports are twice as far apart turns far slower in
// MuJoCo, so the default box's model must not match it.
TEST(MujocoAgreement, DetectsADifferentBody) {
  const Body box = Body::fromYamlFile(std::string(POINT_PUSH_SOURCE_DIR) + "/config/box.yaml");
  std::vector<SupportSpec> wide = box.supportSpecs();
  for (auto& s : wide) s.position *= 1.6;
  const Body other = box.withSupports(wide);
  const double w_model = dynamicSteadyOmega(PointContactModel(box), 0.1, 0.5);
  const double w_other = PinPushHarness(other).steadyOmega(0.1, 0.5, 4.0, 1.6);
  EXPECT_GT(std::abs(w_other - w_model), 0.03 * std::abs(w_model));
}

TEST(MujocoAgreement, RefusesBadParameters) {
  const Body box = Body::thesisBox();
  PinHarnessParams p;
  p.timestep = 0.0;
  EXPECT_THROW(PinPushHarness(box, p), SimError);
  EXPECT_THROW(PinPushHarness(box).steadyOmega(-0.1, 0.5, 4.0, 1.0), SimError);
}
