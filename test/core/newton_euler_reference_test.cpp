// Checks the fixed-contact pushing model (point_push::PointContactModel, thesis Eq. 2.17) against
// an INDEPENDENT reference: a free 3-DOF rigid body (x, y, theta, vx, vy, omega) integrated with
// Newton-Euler, written entirely in this file. The reference shares no code with point_push: its
// parameters are literal constants (thesis Table 2.2, checked against config/box.yaml), its normal
// loads, friction law, rotation maths and RK4 integrator are its own.
//
// In the reference the contact is not a kinematic constraint but a stiff spring-damper PIN: a
// pusher point P moves at speed v in the direction R(theta) n_phi (the body-fixed pushing
// direction, so it follows the heading) and pulls the body's contact point C = o + R p_c with
//   F = k (P - C) + c (P_dot - C_dot).
// Newton:  m a = F + sum_i f_i;   Euler about the centre of mass:  I alpha = (R p_c) x F + sum_i (R
// p_i) x f_i; support friction f_i = -mu_i N_i v_i / sqrt(|v_i|^2 + eps^2) with N_i = m g / 4. Only
// the model's public interface is used for the model side (Body, PointContactModel,
// AdaptiveIntegrator).
#include <gtest/gtest.h>

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>

#include "point_push/mechanics/body.h"
#include "point_push/mechanics/integrators.h"
#include "point_push/mechanics/point_contact_model.h"

namespace {

// ------------------------------------------------------------------------------------------------
// Reference: free rigid body + spring-damper pin (nothing below uses point_push).
// ------------------------------------------------------------------------------------------------

// Thesis Table 2.2 default box, written again (not read through point_push::Body).
constexpr double kRefMass = 2.0;          // [kg]
constexpr double kRefInertia = 0.03;      // [kg m^2] about the centre of mass
constexpr double kRefGravity = 9.81;      // [m/s^2]
constexpr double kRefMu = 0.3;            // [-] floor friction of every support
constexpr double kRefFrictionEps = 1e-4;  // [m/s] regularisation speed, same sqrt form as the model
const std::array<Eigen::Vector2d, 4> kRefSupports = {
    Eigen::Vector2d(0.15, 0.15), Eigen::Vector2d(-0.15, 0.15), Eigen::Vector2d(-0.15, -0.15),
    Eigen::Vector2d(0.15, -0.15)};

// Pin stiffness and damping. The pin force is at most of the order of the total friction,
// mu m g = 5.9 N, plus inertial forces of the same order, so the pin deflection F/k is ~1e-5 m with
// k = 1e6 N/m: 0.1 % of the smallest position tolerance (1 cm at v = 0.1 m/s) and, over a 0.15 m
// lever, ~1e-4 rad of heading (1 % of the 0.01 rad heading floor). A deflection that is steady in
// the body frame makes C move relative to P by only omega x deflection (~1e-5 m/s), so it does not
// accumulate into a drift of the pushing speed either. Measured: the remaining model-reference
// differences (~0.1-0.2 % of the tolerances) scale as 1/k (ten times larger with k = 1e5) and do
// not change when h is halved or raised to 5e-5 s, i.e. they are the pin compliance, not
// integration error. Damping c = 2 sqrt(k m): critical for the translational mode along p_c
// (effective mass m); the mode across p_c has the smaller effective mass 1 / (1/m + |p_c|^2 / I)
// (0.8 kg for a face contact, 0.5 kg for the corner) and is over-damped, so the pin does not ring.
constexpr double kPinStiffness = 1e6;                                  // [N/m]
const double kPinDamping = 2.0 * std::sqrt(kPinStiffness * kRefMass);  // [N s/m] = 2828

// Fixed RK4 step. The stiffest eigenvalue of the reference is the fast over-damped pin mode of the
// corner contact: s^2 + (c/m_eff) s + k/m_eff = 0 with m_eff = 0.5 kg gives s = -5.3e3 1/s (face
// contact: -3.5e3 1/s). With h = 2e-5 s, |h s| = 0.11: far inside RK4's stability limit (2.78) and
// with a per-step relative error ~ (h s)^5 / 120 ~ 1e-7. Even a support that sticks (friction slope
// mu N / eps = 1.5e4 N s/m per support, |h s| <= 0.6 for all four on 2 kg) would stay stable.
// h divides the 0.1 s sampling interval exactly (5000 steps).
constexpr double kRefStep = 2e-5;  // [s]

struct RefParams {
  double mass = kRefMass;
  double inertia = kRefInertia;
  Eigen::Vector2d contact{-0.15, 0.0};  // body frame
};

// State: 0 x, 1 y, 2 theta, 3 vx, 4 vy, 5 omega (object centre, world), 6 Px, 7 Py (pusher point).
using RefState = Eigen::Matrix<double, 8, 1>;

inline Eigen::Vector2d refRotate(double theta, const Eigen::Vector2d& p) {
  const double c = std::cos(theta), s = std::sin(theta);
  return {c * p.x() - s * p.y(), s * p.x() + c * p.y()};
}
inline double refCross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}
// omega x r for a vertical angular velocity omega.
inline Eigen::Vector2d refOmegaCross(double omega, const Eigen::Vector2d& r) {
  return {-omega * r.y(), omega * r.x()};
}

class NewtonEulerReference {
 public:
  NewtonEulerReference(const RefParams& p, double v, double phi)
      : p_(p), v_(v), n_phi_(std::cos(phi), std::sin(phi)) {
    normal_ = p_.mass * kRefGravity / static_cast<double>(kRefSupports.size());  // symmetric layout
  }

  // Object at the origin, theta = 0, already moving with the contact at speed v (omega = 0, so the
  // centre moves like the contact), pin relaxed (P = C).
  RefState initialState() const {
    RefState s = RefState::Zero();
    const Eigen::Vector2d vo = v_ * refRotate(0.0, n_phi_);
    s(3) = vo.x();
    s(4) = vo.y();
    const Eigen::Vector2d c = refRotate(0.0, p_.contact);
    s(6) = c.x();
    s(7) = c.y();
    return s;
  }

  RefState derivative(const RefState& s) const {
    const Eigen::Vector2d vo(s(3), s(4));
    const double th = s(2), w = s(5);
    // Pin: pusher point P and the body's contact point C.
    const Eigen::Vector2d rc = refRotate(th, p_.contact);
    const Eigen::Vector2d c_pos = Eigen::Vector2d(s(0), s(1)) + rc;
    const Eigen::Vector2d c_vel = vo + refOmegaCross(w, rc);
    const Eigen::Vector2d p_vel = v_ * refRotate(th, n_phi_);
    const Eigen::Vector2d f_pin =
        kPinStiffness * (Eigen::Vector2d(s(6), s(7)) - c_pos) + kPinDamping * (p_vel - c_vel);
    Eigen::Vector2d force = f_pin;
    double torque = refCross(rc, f_pin);
    // Support friction, regularised Coulomb.
    for (const Eigen::Vector2d& pi : kRefSupports) {
      const Eigen::Vector2d ri = refRotate(th, pi);
      const Eigen::Vector2d vi = vo + refOmegaCross(w, ri);
      const Eigen::Vector2d fi =
          -kRefMu * normal_ / std::sqrt(vi.squaredNorm() + kRefFrictionEps * kRefFrictionEps) * vi;
      force += fi;
      torque += refCross(ri, fi);
    }
    RefState d;
    d << vo.x(), vo.y(), w, force.x() / p_.mass, force.y() / p_.mass, torque / p_.inertia,
        p_vel.x(), p_vel.y();
    return d;
  }

  // Classical RK4, n steps of h.
  void advance(RefState& s, int n, double h) const {
    for (int k = 0; k < n; ++k) {
      const RefState k1 = derivative(s);
      const RefState k2 = derivative(s + 0.5 * h * k1);
      const RefState k3 = derivative(s + 0.5 * h * k2);
      const RefState k4 = derivative(s + h * k3);
      s += (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
    }
  }

  // Pin deflection |P - C| [m].
  double pinDeflection(const RefState& s) const {
    const Eigen::Vector2d c = Eigen::Vector2d(s(0), s(1)) + refRotate(s(2), p_.contact);
    return (Eigen::Vector2d(s(6), s(7)) - c).norm();
  }

 private:
  RefParams p_;
  double v_;
  Eigen::Vector2d n_phi_;
  double normal_;
};

// ------------------------------------------------------------------------------------------------
// Comparison
// ------------------------------------------------------------------------------------------------

constexpr double kPushDuration = 10.0;   // [s]
constexpr double kSampleInterval = 0.1;  // [s]
constexpr int kSamples = 100;
constexpr double kRelTol = 0.01;  // 1 %
// Heading floor: when the body barely turns, 1 % of max |theta| would fall below what the
// comparison can resolve (the sub-millisecond start-up transient of the pin, ~1e-4 rad of pin
// compliance) and would demand more of the heading than of the position: 0.01 rad over the 0.15 m
// contact lever is 1.5 mm, well inside the smallest position tolerance (1 cm).
constexpr double kHeadingFloor = 0.01;  // [rad]

struct Comparison {
  double max_pos_err = 0.0;      // [m]
  double max_heading_err = 0.0;  // [rad]
  double max_abs_theta = 0.0;    // [rad], reference
  double final_omega_model = 0.0;
  double final_omega_ref = 0.0;
  double max_pin_deflection = 0.0;  // [m]
  double pos_tol = 0.0, heading_tol = 0.0, omega_tol = 0.0;

  double posFraction() const { return max_pos_err / pos_tol; }
  double headingFraction() const { return max_heading_err / heading_tol; }
  double omegaFraction() const { return std::abs(final_omega_ref - final_omega_model) / omega_tol; }
};

point_push::Body defaultBox() {
  return point_push::Body::fromYamlFile(std::string(POINT_PUSH_SOURCE_DIR) + "/config/box.yaml");
}

// Pushes the model body and the reference body side by side and collects the worst errors over the
// 0.1 s samples.
Comparison compare(const point_push::Body& model_body, const RefParams& ref, double v, double phi) {
  const point_push::PointContactModel model(model_body);
  point_push::AdaptiveIntegrator integ;
  const auto f = [&](double, const point_push::PushState& s) {
    return model.derivative(s, v, phi);
  };
  point_push::PushState ms = point_push::PushState::Zero();

  const NewtonEulerReference reference(ref, v, phi);
  RefState rs = reference.initialState();
  const int steps_per_sample = static_cast<int>(std::lround(kSampleInterval / kRefStep));

  Comparison c;
  for (int k = 1; k <= kSamples; ++k) {
    const double t0 = (k - 1) * kSampleInterval, t1 = k * kSampleInterval;
    integ.advance(f, t0, ms, t1);
    reference.advance(rs, steps_per_sample, kRefStep);
    c.max_pos_err = std::max(c.max_pos_err, std::hypot(rs(0) - ms(0), rs(1) - ms(1)));
    c.max_heading_err = std::max(c.max_heading_err, std::abs(rs(2) - ms(2)));
    c.max_abs_theta = std::max(c.max_abs_theta, std::abs(rs(2)));
    c.max_pin_deflection = std::max(c.max_pin_deflection, reference.pinDeflection(rs));
  }
  c.final_omega_model = ms(3);
  c.final_omega_ref = rs(5);
  c.pos_tol = kRelTol * v * kPushDuration;
  c.heading_tol = std::max(kRelTol * c.max_abs_theta, kHeadingFloor);
  c.omega_tol = kRelTol * std::abs(c.final_omega_model);
  return c;
}

void expectAgreement(const Comparison& c) {
  // Tolerances (1 %): the model is the exact rigid-contact limit of the reference, so the remaining
  // differences are the pin compliance (~1e-5 m, ~1e-4 rad), the pin's start-up transient
  // (~1 ms) and integration error (both integrators far below 1e-6 relative): 1 % leaves a wide
  // margin for those and still catches any wrong term of Eq. 2.17 that matters (see
  // WrongInertiaModelIsDetected).
  // Position: 1 % of the distance pushed, v * 10 s.
  EXPECT_LE(c.max_pos_err, c.pos_tol) << "position error " << c.max_pos_err << " m";
  // Heading: 1 % of the largest |theta| of the reference, at least 0.01 rad (kHeadingFloor).
  EXPECT_LE(c.max_heading_err, c.heading_tol) << "heading error " << c.max_heading_err << " rad";
  // Final omega: 1 % of the model's final |omega| (the steady turning rate).
  EXPECT_LE(std::abs(c.final_omega_ref - c.final_omega_model), c.omega_tol)
      << "final omega: model " << c.final_omega_model << ", reference " << c.final_omega_ref;
  // The pin must really be rigid on the scale of the tolerance (justification of kPinStiffness).
  EXPECT_LT(c.max_pin_deflection, 0.01 * c.pos_tol) << "pin deflection " << c.max_pin_deflection;
  std::printf(
      "    errors / tolerance: position %.4f, heading %.4f, final omega %.4f "
      "(omega model %.6f ref %.6f rad/s, max |theta| %.3f rad, max pin deflection %.2e m)\n",
      c.posFraction(), c.headingFraction(), c.omegaFraction(), c.final_omega_model,
      c.final_omega_ref, c.max_abs_theta, c.max_pin_deflection);
}

// The reference's literal constants must describe the body the model loads, or the comparison says
// nothing.
TEST(NewtonEulerReference, ReferenceConstantsMatchDefaultBox) {
  const point_push::Body body = defaultBox();
  EXPECT_DOUBLE_EQ(body.mass(), kRefMass);
  EXPECT_DOUBLE_EQ(body.inertia(), kRefInertia);
  EXPECT_DOUBLE_EQ(body.contact().x(), -0.15);
  EXPECT_DOUBLE_EQ(body.contact().y(), 0.0);
  ASSERT_EQ(body.supports().size(), kRefSupports.size());
  for (size_t i = 0; i < kRefSupports.size(); ++i) {
    SCOPED_TRACE("support " + std::to_string(i));
    EXPECT_DOUBLE_EQ(body.supports()[i].position.x(), kRefSupports[i].x());
    EXPECT_DOUBLE_EQ(body.supports()[i].position.y(), kRefSupports[i].y());
    EXPECT_DOUBLE_EQ(body.supports()[i].mu, kRefMu);
  }
}

class FaceContactAgreement : public ::testing::TestWithParam<double> {};

// Face contact (-0.15, 0), phi = 0.5 rad, 10 s push, v = 0.1, 0.5, 1.0 m/s.
TEST_P(FaceContactAgreement, ModelMatchesNewtonEulerReference) {
  const double v = GetParam(), phi = 0.5;
  RefParams ref;
  ref.contact = Eigen::Vector2d(-0.15, 0.0);
  const Comparison c = compare(defaultBox(), ref, v, phi);
  std::printf("  v = %.1f m/s, phi = %.1f rad, face contact (-0.15, 0)\n", v, phi);
  expectAgreement(c);
}

INSTANTIATE_TEST_SUITE_P(PushSpeeds, FaceContactAgreement, ::testing::Values(0.1, 0.5, 1.0));

// Corner contact (-0.15, -0.15) (on a support), phi = 0.3 rad, 0.5 m/s, same tolerances.
TEST(NewtonEulerReference, CornerContactMatches) {
  const double v = 0.5, phi = 0.3;
  RefParams ref;
  ref.contact = Eigen::Vector2d(-0.15, -0.15);
  const Comparison c = compare(defaultBox().withContact({-0.15, -0.15}), ref, v, phi);
  std::printf("  v = %.1f m/s, phi = %.1f rad, corner contact (-0.15, -0.15)\n", v, phi);
  expectAgreement(c);
}

// The comparison can fail: a model whose inertia is wrong (0.06 instead of 0.03 kg m^2) must differ
// from the (correct, 0.03) reference by more than the tolerance at 1 m/s, phi = 0.5. The steady
// turning rate does not depend on the inertia, so this is detected through the transient only: a
// demanding check of the tolerances' power to resolve a wrong model. Measured: position error
// 1.10 x tolerance (heading 0.58 x). The 10 % margin is physical (the two bodies really differ),
// far above the ~0.1 % numerical floor of the comparison, and the run is deterministic. Note the
// limits of 1 % tolerances: an inertia error of 50 % (0.045) stays at 0.55 x tolerance even at 1
// m/s, and below 1 m/s a doubled inertia passes too (0.81 x at 0.5 m/s).
TEST(NewtonEulerReference, WrongInertiaModelIsDetected) {
  const double v = 1.0, phi = 0.5;
  RefParams ref;  // correct: inertia 0.03
  const Comparison c = compare(defaultBox().withInertia(0.06), ref, v, phi);
  std::printf(
      "  wrong model (I = 0.06): errors / tolerance: position %.3f, heading %.3f, final omega "
      "%.3f\n",
      c.posFraction(), c.headingFraction(), c.omegaFraction());
  EXPECT_GT(std::max({c.posFraction(), c.headingFraction(), c.omegaFraction()}), 1.0);
}

}  // namespace
