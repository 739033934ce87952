// Finite contact friction and general pusher motions (contact_dynamics.h): the sliding-contact
// model must reduce to the fixed-contact one when mu_c is large, keep the force on the cone's edge
// when it slides, and replay logged pusher paths with the tip touching the face.
#include "point_push/mechanics/contact_dynamics.h"

#include <gtest/gtest.h>

#include <cmath>

#include "point_push/mechanics/integrators.h"
#include "point_push/mechanics/point_contact_model.h"

using namespace point_push;

namespace {

Body defaultBody() {
  return Body::fromYamlFile(std::string(POINT_PUSH_SOURCE_DIR) + "/config/box.yaml");
}

ContactParams params(double mu_c, double radius = 0.0) {
  ContactParams p;
  p.contact_friction = mu_c;
  p.pusher_radius = radius;
  return p;
}

// Gap between the tip and the back face x = -0.15 (outward normal -x) [m].
double backFaceGap(const ContactState& s, double radius) {
  const double c = std::cos(s(2)), sn = std::sin(s(2));
  const Eigen::Vector2d d = s.segment<2>(6) - s.head<2>();
  const double wx = c * d.x() + sn * d.y();
  return -wx - 0.15 - radius;
}

}  // namespace

// With mu_c = 1000 the cone never binds: the full 3-DOF constrained model must follow the reduced
// fixed-contact ODE (Eq. 2.17). Tolerance 1e-6 m and rad over 10 s: both integrate to 1e-8..1e-9
// relative; the constraint stabilisation keeps the pin drift far below that.
TEST(ContactDynamics, LargeContactFrictionReproducesTheStickingModel) {
  const Body b = defaultBody();
  const PointContactModel reduced(b);
  const ContactDynamics dyn(b, params(1000.0));
  for (double v : {0.1, 0.5, 1.0}) {
    SCOPED_TRACE(v);
    const double phi = 0.5;
    const ContactResult r = dyn.simulate(
        bodyFixedPush(v, phi), dyn.initialBodyFixed({0, 0, 0}, v, phi), 0.0, 10.0, 0.1, true);
    ASSERT_TRUE(r.end_reason.empty()) << r.end_reason;
    AdaptiveIntegrator integ;
    PushState s = PushState::Zero();
    auto f = [&](double, const PushState& y) { return reduced.derivative(y, v, phi); };
    for (size_t k = 0; k < r.samples.size(); ++k) {
      if (k > 0) integ.advance(f, r.samples[k - 1].t, s, r.samples[k].t);
      const auto& c = r.samples[k];
      EXPECT_EQ(c.mode, ContactMode::Stick);
      EXPECT_NEAR(c.state(0), s(0), 1e-6);
      EXPECT_NEAR(c.state(1), s(1), 1e-6);
      EXPECT_NEAR(c.state(2), s(2), 1e-6);
      EXPECT_NEAR(c.state(5), s(3), 1e-6);
      EXPECT_NEAR(c.contact_body.y(), 0.0, 1e-6);  // the contact stays put on the body
    }
    // And the contact force is the reduced model's (Eq. 2.15): 1e-4 N of a few newtons.
    const auto& last = r.samples.back();
    const Eigen::Vector2d fc = reduced.contactForce(v, phi, s(3));
    EXPECT_NEAR(last.normal_force, fc.x(), 1e-4);       // inward normal of the back face is +x
    EXPECT_NEAR(last.tangential_force, -fc.y(), 1e-4);  // face tangent D n_out = (0, -1)
  }
}

// With mu_c = 0.05 a push at 0.5 rad to the face normal must slide: the contact moves along the
// face and, while sliding, |lambda_t| = mu_c lambda_n (to 1e-9 relative: it is an equation of the
// linear solve); in stick, inside the cone. The normal force never goes negative in contact.
TEST(ContactDynamics, SmallContactFrictionSlidesWithTheForceOnTheConeEdge) {
  const Body b = defaultBody();
  const double mu_c = 0.05;
  const ContactDynamics dyn(b, params(mu_c));
  const ContactResult r = dyn.simulate(
      bodyFixedPush(0.3, 0.5), dyn.initialBodyFixed({0, 0, 0}, 0.3, 0.5), 0.0, 0.5, 0.005, true);
  int sliding = 0;
  for (const auto& s : r.samples) {
    if (s.mode == ContactMode::Separated) continue;
    EXPECT_GE(s.normal_force, 0.0);
    if (s.mode == ContactMode::Slide) {
      ++sliding;
      EXPECT_NEAR(std::abs(s.tangential_force), mu_c * s.normal_force, 1e-9 * s.normal_force);
    } else {
      EXPECT_LE(std::abs(s.tangential_force), mu_c * s.normal_force * (1 + 1e-9));
    }
  }
  EXPECT_GT(sliding, 10);
  // The pusher's tangential velocity component is +y in the body frame (phi > 0): it slides that
  // way.
  EXPECT_GT(r.samples.back().contact_body.y(), 0.01);
}

// A "push" whose direction leaves the body (pulling) separates at once.
TEST(ContactDynamics, PullingSeparates) {
  const Body b = defaultBody();
  const ContactDynamics dyn(b, params(0.5));
  const ContactResult r = dyn.simulate(
      bodyFixedPush(0.3, M_PI), dyn.initialBodyFixed({0, 0, 0}, 0.3, M_PI), 0.0, 1.0, 0.01, true);
  EXPECT_NE(r.end_reason.find("contact lost"), std::string::npos) << r.end_reason;
  EXPECT_LE(r.samples.size(), 2u);
}

// A round tip pushing straight through the centre of the back face from rest: an inelastic impact
// (the body takes the tip's speed at once, no spin by symmetry), then pure translation with the tip
// touching (gap 1e-7 m: Baumgarte-stabilised constraint, adaptive steps at 1e-8 relative).
TEST(ContactDynamics, PathPushThroughTheCentreTranslates) {
  const Body b = defaultBody();
  const double r = 0.05, v = 0.2;
  const PusherPath path({0.0, 5.0},
                        {Eigen::Vector2d(-0.15 - r, 0.0), Eigen::Vector2d(-0.15 - r + 5 * v, 0.0)});
  ContactDynamics dyn(b, params(0.5, r));
  const ContactState s0 = dyn.initialForPath({0, 0, 0}, path);
  const ContactResult res = dyn.simulate(pathPush(path), s0, 0.0, 5.0, 0.05, false);
  ASSERT_TRUE(res.end_reason.empty()) << res.end_reason;
  for (const auto& s : res.samples) {
    EXPECT_NE(s.mode, ContactMode::Separated);
    EXPECT_NEAR(s.state(3), v, 1e-7);
    EXPECT_NEAR(s.state(2), 0.0, 1e-9);
    EXPECT_NEAR(backFaceGap(s.state, r), 0.0, 1e-7);
  }
  EXPECT_NEAR(res.samples.back().state(0), 5 * v, 1e-6);
}

// A round tip (r = 0.1 m) on a curved path off the centre line: the body turns, the contact rolls
// along the face, and the tip stays on the face (gap within 1e-6 m) while in contact.
TEST(ContactDynamics, CurvedPathKeepsTheTipOnTheFace) {
  const Body b = defaultBody();
  const double r = 0.1;
  std::vector<double> t;
  std::vector<Eigen::Vector2d> p;
  for (int k = 0; k <= 50; ++k) {
    const double tk = 0.1 * k;
    t.push_back(tk);
    p.emplace_back(-0.15 - r + 0.15 * tk, 0.03 + 0.01 * tk * tk);
  }
  const PusherPath path(t, p);
  ContactDynamics dyn(b, params(0.8, r));
  const ContactResult res =
      dyn.simulate(pathPush(path), dyn.initialForPath({0, 0, 0}, path), 0.0, 5.0, 0.05, false);
  double max_turn = 0.0, travel = 0.0;
  for (const auto& s : res.samples) {
    if (s.mode != ContactMode::Separated) {
      EXPECT_NEAR(backFaceGap(s.state, r), 0.0, 1e-6);
    }
    max_turn = std::max(max_turn, std::abs(s.state(2)));
    travel = std::abs(s.contact_body.y() - 0.03);
  }
  EXPECT_GT(max_turn, 0.05);
  EXPECT_GT(travel, 1e-3);  // the contact moved along the face (rolling and/or sliding)
}

// A tip that backs away leaves the body sliding freely; friction stops it (mu g = 2.94 m/s^2 stops
// 0.2 m/s in 0.07 s, so by 1 s the body is at rest to within the regularisation's creep).
TEST(ContactDynamics, SeparatedBodyComesToRest) {
  const Body b = defaultBody();
  const double r = 0.05;
  const PusherPath path({0.0, 0.5, 1.0}, {Eigen::Vector2d(-0.2, 0.0), Eigen::Vector2d(-0.1, 0.0),
                                          Eigen::Vector2d(-0.5, 0.0)});
  ContactDynamics dyn(b, params(0.5, r));
  const ContactResult res =
      dyn.simulate(pathPush(path), dyn.initialForPath({0, 0, 0}, path), 0.0, 1.0, 0.01, false);
  EXPECT_EQ(res.samples.back().mode, ContactMode::Separated);
  EXPECT_LT(res.samples.back().state.segment<3>(3).norm(), 1e-3);
  EXPECT_GT(res.samples.back().state(0), 0.05);  // it was pushed before the tip backed away
}

TEST(ContactDynamics, RefusesImpossibleSetUps) {
  const Body b = defaultBody();
  EXPECT_THROW(ContactDynamics(b.withContact({-0.15, -0.15}), params(0.5)), BodyError);  // corner
  const PusherPath inside({0.0, 1.0}, {Eigen::Vector2d(0.0, 0.0), Eigen::Vector2d(1.0, 0.0)});
  ContactDynamics dyn(b, params(0.5, 0.05));
  EXPECT_THROW(dyn.initialForPath({0, 0, 0}, inside), PathError);
  ContactParams bad = params(0.5);
  bad.pusher_radius = -0.1;
  EXPECT_THROW(ContactDynamics(b, bad), BodyError);
}
