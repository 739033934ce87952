// The fixed-contact dynamic model (Eq. 2.17, corrected), the quasi-static model (Eq. 2.18) and the
// steady state (Sec. 2.4): physical properties the thesis states or that follow from mechanics.
#include <gtest/gtest.h>

#include <cmath>

#include "point_push/mechanics/integrators.h"
#include "point_push/mechanics/point_contact_model.h"
#include "point_push/mechanics/quasi_static_model.h"
#include "point_push/mechanics/steady_state.h"

using namespace point_push;

namespace {

Body defaultBody() {
  return Body::fromYamlFile(std::string(POINT_PUSH_SOURCE_DIR) + "/config/box.yaml");
}

// A body with no symmetry: unequal floor friction and an off-centre contact, so that the mirror and
// friction-centre tests cannot pass by symmetry alone.
Body asymmetricBody() {
  std::vector<SupportSpec> s = {{{0.15, 0.15}, 0.2, {}},
                                {{-0.15, 0.15}, 0.3, {}},
                                {{-0.15, -0.15}, 0.4, {}},
                                {{0.15, -0.15}, 0.5, {}}};
  return Body(2.0, 0.03, {0.3, 0.3}, {-0.15, 0.05}, s);
}

// 10 s push at 1 ms RK4 steps (the optimizer's integrator), returning the samples every 0.1 s.
std::vector<PushState> push(const PointContactModel& m, double v, double phi,
                            double duration = 10.0) {
  auto f = [&](double, const PushState& s) { return m.derivative(s, v, phi); };
  PushState s = PushState::Zero();
  std::vector<PushState> out{s};
  const double h = 1e-3;
  const int n = static_cast<int>(std::lround(duration / h));
  for (int k = 1; k <= n; ++k) {
    s = rk4Step(f, (k - 1) * h, s, h);
    if (k % 100 == 0) out.push_back(s);
  }
  return out;
}

}  // namespace

// Table 3.4 / Sec. 2.4.2: friction and inertial forces both scale with the density, so the motion
// is identical. Tolerance 1e-12 relative: the equations are identical up to rounding.
TEST(PointContactModel, MassInvarianceUnderDensityScaling) {
  const Body b = defaultBody();
  for (double k : {0.25, 1.5, 4.0}) {
    SCOPED_TRACE(k);
    const auto a = push(PointContactModel(b), 0.5, 0.5);
    const auto c = push(PointContactModel(b.withDensityScaled(k)), 0.5, 0.5);
    for (size_t i = 0; i < a.size(); ++i)
      for (int j = 0; j < 4; ++j) EXPECT_NEAR(a[i](j), c[i](j), 1e-12 * (1.0 + std::abs(a[i](j))));
  }
}

// Fig. 2.24: the steady state does not depend on the moment of inertia (omega_dot = 0 does not
// involve I), but the transient does (Fig. 2.25): a larger inertia settles later. Tolerance 1e-10
// rad/s: the root is bisected to 1e-15 relative; 1e-10 leaves room for the scan's rounding.
TEST(SteadyState, IndependentOfInertiaButTransientIsNot) {
  const Body b = defaultBody();
  for (double v : {0.1, 0.5, 1.0}) {
    SCOPED_TRACE(v);
    double previous_settling = 0.0;
    const double w_ref = dynamicSteadyOmega(PointContactModel(b), v, 0.5);
    for (double inertia : {0.005, 0.03, 0.125}) {
      const PointContactModel m(b.withInertia(inertia));
      const double w = dynamicSteadyOmega(m, v, 0.5);
      EXPECT_NEAR(w, w_ref, 1e-10);
      const double ts = settlingTime(m, v, 0.5, w);
      EXPECT_GT(ts, previous_settling);
      previous_settling = ts;
    }
  }
}

// Sec. 2.4.1, Fig. 2.19: as v -> 0 the dynamic steady state tends to v psi(phi) (within 0.5 % at
// 0.01 m/s, the bound), and the gap widens as v grows (more than 10 % at 1 m/s for the
// default box, where inertia dominates: the figure's curves part by far more than that).
TEST(SteadyState, TendsToQuasiStaticAsSpeedVanishes) {
  const Body b = defaultBody();
  const PointContactModel m(b);
  const QuasiStaticModel q(b);
  for (double phi : {0.2, 0.5, 1.0, -0.7}) {
    SCOPED_TRACE(phi);
    const double psi = q.psi(phi);
    ASSERT_GT(std::abs(psi), 0.1);  // a real rotation, not the trivial 0 = 0
    double previous_gap = 0.0;
    for (double v : {0.01, 0.1, 0.5, 1.0}) {
      const double gap = std::abs(dynamicSteadyOmega(m, v, phi) - v * psi) / std::abs(v * psi);
      if (v == 0.01) {
        EXPECT_LT(gap, 0.005);
      }
      if (v == 1.0) {
        EXPECT_GT(gap, 0.10);
      }
      EXPECT_GT(gap, previous_gap);
      previous_gap = gap;
    }
  }
}

// The steady state is a root of omega_dot, and the transient actually reaches it: integrating for
// ten settling times ends within 1e-6 relative of omega* (the adaptive integrator's tolerance is
// 1e-9).
TEST(SteadyState, TransientReachesTheSteadyState) {
  const PointContactModel m(defaultBody());
  const double w = dynamicSteadyOmega(m, 0.5, 0.5);
  EXPECT_NEAR(m.angularAcceleration(0.5, 0.5, w), 0.0, 1e-9);
  const double ts = settlingTime(m, 0.5, 0.5, w);
  const auto tr = omegaTransient(m, 0.5, 0.5, 10.0 * ts, ts / 10.0);
  EXPECT_NEAR(tr.back().second, w, 1e-6 * std::abs(w));
  // At the settling time the transient is at the edge of the 2 % band (1e-3: linear interpolation
  // inside a 1 ms step).
  const auto at_ts = omegaTransient(m, 0.5, 0.5, ts, ts);
  EXPECT_NEAR(std::abs(at_ts.back().second - w) / std::abs(w), kSettlingBand, 1e-3);
}

// Mirroring the body about its x axis and phi -> -phi mirrors the motion: (x, y, theta, omega) ->
// (x, -y, -theta, -omega). Tolerance 1e-12 m / rad: exact up to rounding.
TEST(PointContactModel, MirrorSymmetry) {
  const Body b = asymmetricBody();
  const auto a = push(PointContactModel(b), 0.5, 0.4);
  const auto c = push(PointContactModel(b.mirroredY()), 0.5, -0.4);
  ASSERT_GT(std::abs(a.back()(2)), 0.5);  // it does turn
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(a[i](0), c[i](0), 1e-12);
    EXPECT_NEAR(a[i](1), -c[i](1), 1e-12);
    EXPECT_NEAR(a[i](2), -c[i](2), 1e-12);
    EXPECT_NEAR(a[i](3), -c[i](3), 1e-12);
  }
}

// Pushing along the line through the friction centre gives pure translation (Sec. 2.4.1) — the
// friction centre, not the centre of mass: here they differ by 2.5 cm. Tolerance 1e-9 rad over
// 10 s: omega = 0 is an exact equilibrium, only rounding drives it. A push 0.05 rad off that line
// turns the body by far more, so the test can fail.
TEST(PointContactModel, PushThroughFrictionCentreTranslates) {
  const Body b = asymmetricBody();
  const Eigen::Vector2d fc = b.frictionCentre();
  ASSERT_GT(fc.norm(), 0.02);
  const Eigen::Vector2d d = fc - b.contact();
  const double phi = std::atan2(d.y(), d.x());
  const PointContactModel m(b);
  for (double v : {0.1, 1.0}) {
    const auto a = push(m, v, phi);
    for (const auto& s : a) EXPECT_NEAR(s(2), 0.0, 1e-9);
    EXPECT_NEAR(a.back()(0), 10.0 * v * std::cos(phi), 1e-9);
    EXPECT_GT(std::abs(push(m, v, phi + 0.05).back()(2)), 0.05);
  }
}

// Friction dissipates: its power is never positive, and the work-energy balance holds,
// integral(f_c . v_c) + integral(P_friction) = change of kinetic energy, to 1e-6 of the pushing
// work (RK4 at 1 ms and trapezoidal quadrature of the powers at 1 ms).
TEST(PointContactModel, FrictionNeverDoesPositiveWorkAndEnergyBalances) {
  const Body b = asymmetricBody();
  const PointContactModel m(b);
  for (double v : {0.1, 1.0}) {
    SCOPED_TRACE(v);
    const double phi = 0.6;
    const Eigen::Vector2d vc = v * Eigen::Vector2d(std::cos(phi), std::sin(phi));
    auto f = [&](double, const PushState& s) { return m.derivative(s, v, phi); };
    PushState s = PushState::Zero();
    const double h = 1e-3;
    double push_work = 0.0, friction_work = 0.0;
    double p_push = m.contactForce(v, phi, s(3)).dot(vc), p_fric = m.frictionPower(v, phi, s(3));
    const double ke0 = m.kineticEnergy(s, v, phi);
    for (int k = 0; k < 5000; ++k) {
      s = rk4Step(f, k * h, s, h);
      const double pp = m.contactForce(v, phi, s(3)).dot(vc), pf = m.frictionPower(v, phi, s(3));
      EXPECT_LE(pf, 0.0);
      push_work += 0.5 * h * (p_push + pp);
      friction_work += 0.5 * h * (p_fric + pf);
      p_push = pp, p_fric = pf;
    }
    EXPECT_NEAR(push_work + friction_work, m.kineticEnergy(s, v, phi) - ke0,
                1e-6 * std::abs(push_work));
    EXPECT_GT(push_work, 0.0);
  }
}

// The support-friction regularisation (support_friction.h) changes the steady states of case study
// 1 by less than 0.1 % against a 1000 times smaller one (doc/design.md, "Physics notes", asks for
// < 0.1 %).
TEST(PointContactModel, RegularisationEffectIsBelowPointOnePercent) {
  for (const Body& b : {defaultBody(), asymmetricBody()}) {
    const PointContactModel smooth(b), sharp(b, 1e-7);
    for (double phi : {0.1, 0.5, 1.0})
      for (double v : {0.01, 0.1, 0.5, 1.0, 2.0}) {
        const double a = dynamicSteadyOmega(smooth, v, phi), c = dynamicSteadyOmega(sharp, v, phi);
        EXPECT_LT(std::abs(a - c), 1e-3 * std::abs(c)) << "v " << v << " phi " << phi;
      }
  }
}

// Eq. 2.18: psi does not depend on the speed; omega* / v does. psi is odd in phi for a body
// symmetric about its x axis (1e-12: bisection to 1e-14).
TEST(QuasiStaticModel, PsiIsOddForSymmetricBody) {
  const QuasiStaticModel q(defaultBody());
  EXPECT_NEAR(q.psi(0.0), 0.0, 1e-12);
  for (double phi : {0.1, 0.5, 1.2}) EXPECT_NEAR(q.psi(phi), -q.psi(-phi), 1e-12);
  // The friction moment about the contact vanishes at psi (that is its definition).
  const PointContactModel exact(defaultBody(), 1e-12);
  EXPECT_NEAR(exact.frictionMoment(1.0, 0.5, q.psi(0.5)), 0.0, 1e-9);
}

// A push whose direction points out of the body through the contact (pulling) has p_c . n_phi > 0:
// the m v omega (p_c . n_phi) term then feeds the rotation, and beyond some speed no steady state
// exists. The analysis must say so rather than return a number.
TEST(SteadyState, ReportsMissingSteadyState) {
  const PointContactModel m(defaultBody());
  EXPECT_THROW(dynamicSteadyOmega(m, 50.0, M_PI - 0.3), NoSteadyStateError);
}

// The exact Jacobians the planner's sensitivities use, against central finite differences
// (step 1e-6: truncation ~1e-12, rounding ~1e-10; tolerance 1e-6 relative to the entry's scale).
TEST(PointContactModel, JacobiansMatchFiniteDifferences) {
  const PointContactModel m(asymmetricBody());
  for (double v : {0.1, 1.0})
    for (double phi : {-0.4, 0.0, 0.3})
      for (double w : {-1.0, 0.0, 0.7}) {
        const PushState s(0.3, -0.2, 0.8, w);
        Eigen::Matrix4d A;
        Eigen::Vector4d b;
        const PushState d = m.derivative(s, v, phi, A, b);
        EXPECT_LT((d - m.derivative(s, v, phi)).norm(), 1e-14);
        const double h = 1e-6;
        for (int j = 0; j < 4; ++j) {
          PushState sp = s, sm = s;
          sp(j) += h, sm(j) -= h;
          const Eigen::Vector4d fd =
              (m.derivative(sp, v, phi) - m.derivative(sm, v, phi)) / (2 * h);
          for (int i = 0; i < 4; ++i)
            EXPECT_NEAR(A(i, j), fd(i), 1e-6 * (1.0 + std::abs(fd(i))))
                << "A(" << i << "," << j << ")";
        }
        const Eigen::Vector4d fd =
            (m.derivative(s, v, phi + h) - m.derivative(s, v, phi - h)) / (2 * h);
        for (int i = 0; i < 4; ++i)
          EXPECT_NEAR(b(i), fd(i), 1e-6 * (1.0 + std::abs(fd(i)))) << "b(" << i << ")";
      }
}
