#include "point_push/mechanics/contact_dynamics.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "contact_equations.h"
#include "point_push/mechanics/integrators.h"

namespace point_push {
namespace {

namespace si = state_index;

inline Eigen::Vector2d perp(const Eigen::Vector2d& p) { return {-p.y(), p.x()}; }  // D p, Eq. 2.4
inline double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}
inline Eigen::Matrix2d rotation(double th) {
  Eigen::Matrix2d r;
  r << std::cos(th), -std::sin(th), std::sin(th), std::cos(th);
  return r;
}
inline double sign(double x) { return x >= 0.0 ? 1.0 : -1.0; }

// Gap [m] at which a separated tip counts as touching again.
constexpr double kTouchTol = 1e-9;

}  // namespace

const char* toString(ContactMode m) {
  switch (m) {
    case ContactMode::Stick:
      return "stick";
    case ContactMode::Slide:
      return "slide";
    case ContactMode::Separated:
      return "separated";
  }
  return "?";
}

PusherMotion bodyFixedPush(double v, double phi) {
  const Eigen::Vector2d n(std::cos(phi), std::sin(phi));
  return [v, n](double, const ContactState& s) {
    const Eigen::Matrix2d r = rotation(s(si::kTheta));
    return PusherCommand{v * r * n, v * s(si::kOmega) * r * perp(n)};
  };
}

PusherMotion pathPush(const PusherPath& path) {
  return [path](double t, const ContactState&) {
    Eigen::Vector2d p, v, a;
    path.evaluate(t, p, v, a);
    return PusherCommand{v, a};
  };
}

PusherMotion drivePush(const std::vector<DriveSegment>& segments) {
  if (segments.empty()) throw BodyError("drive: at least one (v, omega) segment is needed");
  for (const auto& g : segments)
    if (!(g.duration > 0.0) || !std::isfinite(g.v) || !std::isfinite(g.omega))
      throw BodyError("drive: each segment needs a duration > 0 and finite v, omega");
  return [segments](double t, const ContactState& s) {
    double end = 0.0;
    const DriveSegment* g = &segments.back();
    for (const auto& seg : segments) {
      end += seg.duration;
      if (t < end) {
        g = &seg;
        break;
      }
    }
    const Eigen::Vector2d heading(std::cos(s(si::kGamma)), std::sin(s(si::kGamma)));
    return PusherCommand{g->v * heading, g->v * g->omega * perp(heading), g->omega, 0.0};
  };
}

std::vector<double> driveBreakpoints(const std::vector<DriveSegment>& segments) {
  std::vector<double> out;
  double end = 0.0;
  for (size_t i = 0; i + 1 < segments.size(); ++i) out.push_back(end += segments[i].duration);
  return out;
}

// Everything about where the tip is relative to the face, in the body frame.
struct ContactDynamics::Geometry {
  Eigen::Matrix2d R;
  Eigen::Vector2d w;        // tip centre relative to the object, body frame
  double gap;               // n_b . w - d - r
  double along;             // s = t_b . w: position of the contact along the face
  Eigen::Vector2d contact;  // contact point on the face, body frame
  Eigen::Vector2d lever;    // R * contact, world
};

ContactDynamics::ContactDynamics(const Body& body, const ContactParams& params)
    : body_(body), p_(params) {
  if (!(params.pusher_radius >= 0.0) || !std::isfinite(params.pusher_radius))
    throw BodyError("pusher radius: must be >= 0 and finite");
  if (!(params.contact_friction >= 0.0))
    throw BodyError("contact friction: must be >= 0 (infinity for a perfectly rough contact)");
  if (!(params.friction_regularisation > 0.0))
    throw BodyError("friction regularisation: must be > 0");
  if (!(params.max_step > 0.0)) throw BodyError("max step: must be > 0");
  const auto inward = body.contactFaceNormal();
  if (!inward)
    throw BodyError(
        "contact: at a corner of the footprint the contact normal is undefined; the "
        "sliding-contact model needs the contact on a face");
  selectFace(-*inward);
}

void ContactDynamics::selectFace(const Eigen::Vector2d& outward_normal) {
  n_b_ = outward_normal;
  t_b_ = perp(n_b_);
  const Eigen::Vector2d half = body_.footprint() / 2.0;
  const Eigen::Vector2d& centre = body_.footprintCentre();
  d_ = (std::abs(n_b_.x()) > 0.5 ? half.x() : half.y()) + n_b_.dot(centre);
  half_ = std::abs(n_b_.x()) > 0.5 ? half.y() : half.x();
  mid_ = t_b_.dot(centre);
}

ContactDynamics::Geometry ContactDynamics::geometry(const ContactState& s) const {
  Geometry g;
  g.R = rotation(s(si::kTheta));
  g.w = g.R.transpose() * (s.segment<2>(si::kPx) - s.head<2>());
  g.gap = n_b_.dot(g.w) - d_ - p_.pusher_radius;
  g.along = t_b_.dot(g.w);
  g.contact = d_ * n_b_ + g.along * t_b_;
  g.lever = g.R * g.contact;
  return g;
}

ContactDynamics::Solution ContactDynamics::solve(const ContactState& s, const PusherCommand& cmd,
                                                 ContactMode mode, double slip_sign) const {
  namespace ce = contact_equations;
  const ce::Command<double> c{cmd.velocity, cmd.acceleration, cmd.angular_velocity,
                              cmd.angular_acceleration};
  const ce::Solution<double> e =
      ce::solve<double>(body_, ce::Face{n_b_, t_b_, d_}, p_.pusher_radius, p_.contact_friction,
                        p_.stabilisation, p_.friction_regularisation, s, c, mode, slip_sign);
  Solution sol;
  sol.acc = e.acc;
  sol.lambda_n = e.lambda_n;
  sol.lambda_t = e.lambda_t;
  sol.support_power = e.support_power;
  sol.slip = e.slip;
  // The pusher's surface at the contact moves at P_dot + omega_p D (c - P) = P_dot - r omega_p tw.
  const Eigen::Matrix2d R = rotation(s(si::kTheta));
  const Eigen::Vector2d nw = R * n_b_, tw = R * t_b_;
  const Eigen::Vector2d force = -sol.lambda_n * nw + sol.lambda_t * tw;
  sol.pusher_power = mode == ContactMode::Separated
                         ? 0.0
                         : force.dot(cmd.velocity - p_.pusher_radius * cmd.angular_velocity * tw);
  return sol;
}

ContactState ContactDynamics::derivative(const ContactState& s, const PusherCommand& cmd,
                                         ContactMode mode, double slip_sign) const {
  const Solution sol = solve(s, cmd, mode, slip_sign);
  ContactState d;
  d.head<2>() = s.segment<2>(si::kVx);
  d(si::kTheta) = s(si::kOmega);
  d.segment<3>(si::kVx) = sol.acc;
  d.segment<2>(si::kPx) = cmd.velocity;
  d(si::kGamma) = cmd.angular_velocity;
  d(si::kPusherWork) = sol.pusher_power;
  d(si::kSupportWork) = sol.support_power;
  return d;
}

ContactMode ContactDynamics::impact(ContactState& s, const PusherCommand& cmd,
                                    double& slip_sign) const {
  const Geometry g = geometry(s);
  const double m = body_.mass(), I = body_.inertia();
  const Eigen::Vector2d nw = g.R * n_b_, tw = g.R * t_b_;
  const Eigen::Vector2d Drho = perp(g.lever);
  // Velocity of the pusher's surface against the body's material point at the contact.
  const Eigen::Vector2d u = cmd.velocity - p_.pusher_radius * cmd.angular_velocity * tw -
                            (s.segment<2>(si::kVx) + s(si::kOmega) * Drho);
  // Contact mass matrix: the body point's velocity change per impulse J is K J.
  const Eigen::Matrix2d K = Eigen::Matrix2d::Identity() / m + Drho * Drho.transpose() / I;
  Eigen::Vector2d J = K.ldlt().solve(u);  // stick: the body point takes the pusher's velocity
  double jn = -nw.dot(J);
  if (nw.dot(u) >= 0.0 || jn <= 0.0) return ContactMode::Separated;  // not pressing: no impulse
  ContactMode mode = ContactMode::Stick;
  const double jt = tw.dot(J);
  if (std::abs(jt) > p_.contact_friction * jn) {
    slip_sign = sign(jt);
    const Eigen::Vector2d e = -nw + p_.contact_friction * slip_sign * tw;
    J = nw.dot(u) / nw.dot(K * e) * e;  // normal velocity matched, tangential on the cone's edge
    mode = ContactMode::Slide;
  }
  s.segment<2>(si::kVx) += J / m;
  s(si::kOmega) += cross(g.lever, J) / I;
  return mode;
}

ContactState ContactDynamics::initialBodyFixed(const Eigen::Vector3d& pose, double v,
                                               double phi) const {
  ContactState s = ContactState::Zero();
  const Eigen::Matrix2d R = rotation(pose(2));
  s.head<3>() = pose;
  s.segment<2>(si::kVx) = v * R * Eigen::Vector2d(std::cos(phi), std::sin(phi));
  s.segment<2>(si::kPx) = pose.head<2>() + R * (body_.contact() + p_.pusher_radius * n_b_);
  return s;
}

double ContactDynamics::squareHeading() const {
  const Eigen::Vector2d inward = -n_b_;
  return -std::atan2(inward.y(), inward.x());  // turns the inward normal onto +x
}

Eigen::Vector2d ContactDynamics::rolledContact(double disturbance) const {
  // Rolling by delta moves the contact r * delta along D n_in = -t_b on the face (Eq. 2.29).
  return body_.contact() - p_.pusher_radius * disturbance * t_b_;
}

bool ContactDynamics::onFace(const Eigen::Vector2d& contact_body) const {
  return std::abs(t_b_.dot(contact_body) - mid_) <= half_;
}

ContactState ContactDynamics::rolledStart(double disturbance, double v) const {
  const double r = p_.pusher_radius;
  const double theta = squareHeading() + disturbance;
  const Eigen::Vector2d contact = rolledContact(disturbance);
  if (!onFace(contact))
    throw BodyError("rolled start: a disturbance this large rolls the contact off the face");
  const Eigen::Vector2d on_robot =
      r * Eigen::Vector2d(std::cos(disturbance), std::sin(disturbance));
  ContactState s = ContactState::Zero();
  s.head<2>() = on_robot - rotation(theta) * contact;
  s(si::kTheta) = theta;
  s(si::kVx) = v;
  return s;  // robot at the origin, heading 0
}

ContactState ContactDynamics::initialForPath(const Eigen::Vector3d& pose, const PusherPath& path,
                                             double penetration_tolerance, Penetration* report) {
  if (!(penetration_tolerance >= 0.0 && std::isfinite(penetration_tolerance)))
    throw PathError("pusher path: the penetration tolerance must be finite and >= 0");
  Eigen::Vector2d p, v, a;
  path.evaluate(path.startTime(), p, v, a);
  const Eigen::Vector2d w =
      rotation(pose(2)).transpose() * (p - pose.head<2>()) - body_.footprintCentre();
  const Eigen::Vector2d half = body_.footprint() / 2.0;
  // The face whose plane the tip is furthest outside of is the one it faces.
  const Eigen::Vector2d normals[4] = {{1, 0}, {-1, 0}, {0, 1}, {0, -1}};
  double best = -1e300;
  Eigen::Vector2d best_n;
  for (const auto& n : normals) {
    const double dist = n.dot(w) - (std::abs(n.x()) > 0.5 ? half.x() : half.y());
    if (dist > best) best = dist, best_n = n;
  }
  const double depth = p_.pusher_radius - best;
  if (depth > penetration_tolerance + 1e-6) {
    std::ostringstream os;
    os << "pusher path: the tip starts inside the body (penetration " << depth
       << " m at t = " << path.startTime() << " s; the tolerance is " << penetration_tolerance
       << " m)";
    throw PathError(os.str());
  }
  selectFace(best_n);
  ContactState s = ContactState::Zero();
  s.head<3>() = pose;
  // Within the tolerance: the body moved away from the tip, so that the tip touches the face.
  Penetration pen;
  pen.time = path.startTime();
  if (depth > 0.0) {
    pen.depth = depth;
    pen.body_shift = -depth * (rotation(pose(2)) * best_n);
    s.head<2>() += pen.body_shift;
  }
  if (report) *report = pen;
  s.segment<2>(si::kPx) = p;
  return s;
}

ContactResult ContactDynamics::simulate(const PusherMotion& motion, ContactState s, double t0,
                                        double duration, double dt, bool end_on_separation,
                                        const std::vector<double>& breakpoints) const {
  ContactResult out;
  double slip_sign = 1.0;
  ContactMode mode = ContactMode::Separated;
  Solution sol{};

  // Picks the mode for the coming step from the state at its start (modes are frozen over a step).
  // `jump`: the pusher's velocity has just jumped (a breakpoint), so a touching tip takes an
  // impulse.
  auto decide = [&](double t, bool jump) {
    const PusherCommand cmd = motion(t, s);
    const Geometry g = geometry(s);
    const bool touching = g.gap <= kTouchTol && std::abs(g.along - mid_) <= half_;
    if (mode == ContactMode::Separated || jump) {
      if (!touching) {
        mode = ContactMode::Separated;
        sol = solve(s, cmd, mode, slip_sign);
        return;
      }
      // Touching: an approaching tip hits (impulse); then the contact forces decide, as for a tip
      // that arrives with matched velocity (the start of a body-fixed push).
      mode = impact(s, cmd, slip_sign);
      if (mode == ContactMode::Separated) mode = ContactMode::Stick;
    }
    if (mode == ContactMode::Slide) {
      sol = solve(s, cmd, ContactMode::Slide, slip_sign);
      if (sol.slip * slip_sign > 0.0) {
        if (sol.lambda_n < 0.0) mode = ContactMode::Separated, sol = solve(s, cmd, mode, slip_sign);
        return;
      }
      mode = ContactMode::Stick;  // the slip has reversed: try sticking
    }
    sol = solve(s, cmd, ContactMode::Stick, slip_sign);
    if (sol.lambda_n < 0.0) {
      mode = ContactMode::Separated;
      sol = solve(s, cmd, mode, slip_sign);
    } else if (std::abs(sol.lambda_t) > p_.contact_friction * sol.lambda_n) {
      mode = ContactMode::Slide;
      slip_sign = sign(sol.lambda_t);
      sol = solve(s, cmd, mode, slip_sign);
    }
  };
  auto record = [&](double t) {
    const Geometry g = geometry(s);
    out.samples.push_back({t, s, g.contact, mode, sol.lambda_n, sol.lambda_t, sol.slip, g.gap});
  };

  {
    const Geometry g = geometry(s);
    if (g.gap <= kTouchTol && std::abs(g.along - mid_) > half_)
      throw BodyError("contact: the pusher tip is beyond the end of the face");
  }
  decide(t0, false);  // from Separated: a touching tip starts the contact
  record(t0);
  if (end_on_separation && mode == ContactMode::Separated) {
    out.end_reason = "contact lost at t = " + std::to_string(t0) + " s";
    return out;
  }
  AdaptiveOptions opt;
  opt.max_step = std::min(dt, p_.max_step);
  opt.rel_tol = 1e-8;
  opt.abs_tol = 1e-10;
  AdaptiveIntegrator integ(opt);
  std::vector<double> breaks;
  for (double b : breakpoints)
    if (b > t0 && b < t0 + duration) breaks.push_back(b);
  std::sort(breaks.begin(), breaks.end());
  size_t next_break = 0;
  const long n = std::lround(duration / dt);
  double t = t0;
  for (long k = 1; k <= n; ++k) {
    const double t_next = t0 + k * dt;
    while (t < t_next - 1e-12) {
      const double limit =
          next_break < breaks.size() ? std::min(t_next, breaks[next_break]) : t_next;
      auto f = [&](double tt, const ContactState& y) {
        return derivative(y, motion(tt, y), mode, slip_sign);
      };
      t = integ.step(f, t, s, limit);
      const bool at_break = next_break < breaks.size() && t >= breaks[next_break] - 1e-12;
      if (at_break) ++next_break;
      const Geometry g = geometry(s);
      if (mode != ContactMode::Separated && std::abs(g.along - mid_) > half_) {
        record(t);
        out.end_reason =
            "the contact reached the end of the face (a corner) at t = " + std::to_string(t) + " s";
        return out;
      }
      decide(t, at_break && mode != ContactMode::Separated);
      if (end_on_separation && mode == ContactMode::Separated) {
        record(t);
        out.end_reason =
            "contact lost (the normal force would become negative) at t = " + std::to_string(t) +
            " s";
        return out;
      }
    }
    record(t_next);
  }
  return out;
}

}  // namespace point_push
