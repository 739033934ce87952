// point_push simulate / steady.
#include <cmath>
#include <iostream>
#include <limits>

#include "cli.h"
#include "commands.h"
#include "point_push/mechanics/contact_dynamics.h"
#include "point_push/mechanics/integrators.h"
#include "point_push/mechanics/point_contact_model.h"
#include "point_push/mechanics/steady_state.h"
#include "point_push/util/files.h"

namespace point_push {
namespace cli {
namespace {

const char* kSimulateHelp =
    "usage: point_push simulate --body B.yaml --speed V --angle PHI --duration T --out traj.csv\n"
    "                           [--contact X,Y] [--start X,Y,THETA] [--contact-friction MU]\n"
    "                           [--pusher-radius R] [--dt DT]\n"
    "       point_push simulate --body B.yaml --pusher-path P.csv [--pusher-radius R]\n"
    "                           [--contact-friction MU] [--start X,Y,THETA] [--dt DT]\n"
    "                           [--penetration-tolerance D] --out traj.csv\n"
    "\n"
    "Pushes the body (YAML, see config/box.yaml) and writes its motion as CSV.\n"
    "First form: the contact moves at speed V [m/s] in the direction PHI [rad] fixed in the body\n"
    "frame (thesis Eq. 2.17), starting already in motion with omega = 0. Without "
    "--contact-friction\n"
    "the contact is perfectly rough and fixed on the body. Second form: a round pusher tip of\n"
    "radius R [m] follows the logged path P.csv (header t,x,y; world frame), the body starts at "
    "rest.\n"
    "A real log is replayed as it is logged: a line repeated is dropped, and so are a\n"
    "zero-order-hold logger's repeats of a position (a run of one position shorter than 0.1 s;\n"
    "a longer one is a standstill); two positions at one time or times out of order are refused.\n"
    "A tip that starts up to D inside the body (motion capture puts a touching tip a fraction of\n"
    "a millimetre inside the face) is taken as touching: the body is moved out along the face's\n"
    "normal. Deeper, or deeper than D at any time of the replay, is refused (exit 2, nothing\n"
    "written). The second form prints one JSON line:\n"
    "{\"initial_penetration\": [m], \"initial_penetration_time\": [s], \"body_shift\": [dx, dy],\n"
    " \"max_penetration\": [m], \"max_penetration_time\": [s], \"samples\": .., \"duplicates\": "
    "..,\n"
    " \"repeats\": .., \"largest_gap\": [s], \"largest_gap_time\": [s]}\n"
    "\n"
    "  --body B.yaml          body description (required)\n"
    "  --contact X,Y          pushing contact in the body frame [m] (default: the body file's)\n"
    "  --start X,Y,THETA      initial pose of the object centre [m, m, rad] (default 0,0,0)\n"
    "  --speed V              pushing speed [m/s] > 0\n"
    "  --angle PHI            pushing direction in the body frame [rad]\n"
    "  --duration T           simulated time [s] > 0\n"
    "  --pusher-path P.csv    logged pusher path, t not decreasing\n"
    "  --penetration-tolerance D  [m] with --pusher-path (default 0.001)\n"
    "  --pusher-radius R      radius of the pusher tip [m] >= 0 (default 0: a sharp point)\n"
    "  --contact-friction MU  pusher-object friction coefficient >= 0 or 'inf' (default inf);\n"
    "                         when given, the contact may slide and separate\n"
    "  --dt DT                output interval [s] (default 0.01)\n"
    "  --out traj.csv         output: t,x,y,theta,omega (object centre, world frame), plus\n"
    "                         contact_x,contact_y (body frame) and mode when the contact can "
    "slide\n"
    "\n"
    "Limits: speed 0.001..10 m/s, duration (or the path's) at most 3600 s, at most 1e6 output "
    "rows\n"
    "(duration / dt), start within +-1000 m and +-100 rad, pusher radius at most 100 m.\n";

const char* kSteadyHelp =
    "usage: point_push steady --body B.yaml [--contact X,Y] --speed V --angle PHI\n"
    "\n"
    "Prints one JSON object: {\"omega_dynamic\": .., \"omega_quasi_static\": .., "
    "\"settling_time\": ..}\n"
    "[rad/s, rad/s, s]: the steady angular velocity of the full dynamic model reached from omega = "
    "0,\n"
    "the Kurisu-Yoshikawa value v psi(phi) (Eq. 2.18), and the time to come within 2 % of the "
    "first.\n"
    "Speed 0.001..10 m/s.\n";

// [bytes] A logged pusher path: 64 MiB is about two million samples, hours of a 100 Hz log.
constexpr std::size_t kMaxPathFileBytes = std::size_t{64} << 20;

Body loadBody(const Options& o) {
  Body body = Body::fromYamlFile(o.text("body"));
  if (const auto c = o.optionalList("contact", 2)) body = body.withContact({(*c)(0), (*c)(1)});
  return body;
}

Eigen::Vector3d startPose(const Options& o) {
  const auto s = o.optionalList("start", 3);
  const Eigen::Vector3d pose = s ? Eigen::Vector3d(*s) : Eigen::Vector3d::Zero();
  requirePose("start", pose);
  return pose;
}

// A run of `duration` [s] written every dt [s]: bounded, so that a huge duration or a tiny dt is
// refused instead of rounding to an empty CSV (lround overflow) or writing for hours.
void requireOutputSteps(const std::string& duration_name, double duration, double dt) {
  if (!(duration <= kMaxDuration))
    throw UsageError("--" + duration_name + ": at most " + csvNumber(kMaxDuration) +
                     " s of simulated time (got " + csvNumber(duration) + " s)");
  if (!(duration / dt <= kMaxOutputRows))
    throw UsageError("--dt: " + csvNumber(duration) + " s every " + csvNumber(dt) +
                     " s would be more than " + csvNumber(kMaxOutputRows) +
                     " output rows; use a larger --dt");
}

void writeContactCsv(const std::string& path, const ContactResult& r) {
  AtomicFile f(path);
  f.stream() << "t,x,y,theta,omega,contact_x,contact_y,mode\n";
  for (const auto& s : r.samples)
    f.stream() << s.t << ',' << s.state(0) << ',' << s.state(1) << ',' << s.state(2) << ','
               << s.state(5) << ',' << s.contact_body.x() << ',' << s.contact_body.y() << ','
               << toString(s.mode) << '\n';
  f.commit();
}

}  // namespace

int runSimulate(const std::vector<std::string>& args) {
  const Options o(args, {{"body", true},
                         {"contact", true},
                         {"start", true},
                         {"speed", true},
                         {"angle", true},
                         {"duration", true},
                         {"pusher-path", true},
                         {"penetration-tolerance", true},
                         {"pusher-radius", true},
                         {"contact-friction", true},
                         {"dt", true},
                         {"out", true},
                         {"help", false}});
  if (o.has("help")) {
    std::cout << kSimulateHelp;
    return 0;
  }
  const Body body = loadBody(o);
  const Eigen::Vector3d start = startPose(o);
  const double dt = o.optionalNumber("dt").value_or(0.01);
  requirePositive("dt", dt);
  const std::string out = o.text("out");
  ContactParams cp;
  cp.pusher_radius = o.optionalNumber("pusher-radius").value_or(0.0);
  requireNonNegative("pusher-radius", cp.pusher_radius);
  requireRange("pusher-radius", cp.pusher_radius, 0.0, 100.0, "m");
  const auto mu_c = o.optionalNumber("contact-friction", true);
  if (mu_c) requireNonNegative("contact-friction", *mu_c);
  cp.contact_friction = mu_c.value_or(std::numeric_limits<double>::infinity());

  if (const auto path_file = o.optionalText("pusher-path")) {
    for (const char* bad : {"speed", "angle", "duration"})
      if (o.has(bad)) throw UsageError(std::string("--") + bad + " does not go with --pusher-path");
    try {
      // PusherPath reads line by line: a device or a huge file must not reach it.
      checkInputFile(*path_file, kMaxPathFileBytes);
    } catch (const FileError& e) {
      throw UsageError(e.what());
    }
    const double tolerance = o.optionalNumber("penetration-tolerance").value_or(0.001);
    requireRange("penetration-tolerance", tolerance, 0.0, 0.1, "m");
    PathLogReport log;
    const PusherPath path = PusherPath::fromCsv(*path_file, &log);
    requireOutputSteps("pusher-path", path.endTime() - path.startTime(), dt);
    ContactDynamics dyn(body, cp);
    ContactDynamics::Penetration initial;
    const ContactState s0 = dyn.initialForPath(start, path, tolerance, &initial);
    const ContactResult r = dyn.simulate(pathPush(path), s0, path.startTime(),
                                         path.endTime() - path.startTime(), dt, false);
    // A momentary penetration is resolved by the contact model (its constraint is stabilised
    // towards the face); one beyond the tolerance means the log moved the tip through the body.
    double deepest = 0.0, deepest_time = path.startTime();
    for (const ContactSample& s : r.samples)
      if (s.mode != ContactMode::Separated && -s.gap > deepest)
        deepest = -s.gap, deepest_time = s.t;
    if (deepest > tolerance + 1e-6) {
      std::ostringstream e;
      e << "--pusher-path: the tip is " << deepest << " m inside the body at t = " << deepest_time
        << " s (--penetration-tolerance " << tolerance << " m)";
      throw UsageError(e.str());
    }
    writeContactCsv(out, r);
    if (initial.depth > 0.0)
      std::cerr << "point_push simulate: the tip starts " << initial.depth
                << " m inside the body at t = " << initial.time
                << " s: taken as touching, the body moved out by " << initial.depth << " m\n";
    std::cout << "{\"initial_penetration\": " << jsonNumber(initial.depth)
              << ", \"initial_penetration_time\": " << jsonNumber(initial.time)
              << ", \"body_shift\": [" << jsonNumber(initial.body_shift.x()) << ", "
              << jsonNumber(initial.body_shift.y())
              << "], \"max_penetration\": " << jsonNumber(std::max(deepest, initial.depth))
              << ", \"max_penetration_time\": "
              << jsonNumber(deepest > initial.depth ? deepest_time : initial.time)
              << ", \"samples\": " << log.samples << ", \"duplicates\": " << log.duplicates
              << ", \"repeats\": " << log.repeats
              << ", \"largest_gap\": " << jsonNumber(log.largest_gap)
              << ", \"largest_gap_time\": " << jsonNumber(log.largest_gap_time) << "}" << std::endl;
    if (!r.end_reason.empty())
      std::cerr << "point_push simulate: push ended early: " << r.end_reason << "\n";
    return 0;
  }

  const double v = o.number("speed");
  requirePositive("speed", v);
  requireRange("speed", v, kMinSpeed, kMaxSpeed, "m/s");
  const double phi = o.number("angle");
  const double duration = o.number("duration");
  requirePositive("duration", duration);
  requireOutputSteps("duration", duration, dt);
  if (mu_c || cp.pusher_radius > 0.0) {
    ContactDynamics dyn(body, cp);
    const ContactResult r = dyn.simulate(bodyFixedPush(v, phi), dyn.initialBodyFixed(start, v, phi),
                                         0.0, duration, dt, true);
    writeContactCsv(out, r);
    if (!r.end_reason.empty())
      std::cerr << "point_push simulate: push ended early: " << r.end_reason << "\n";
    return 0;
  }
  // Fixed, perfectly rough contact: Eq. 2.17 with the adaptive integrator.
  const PointContactModel model(body);
  auto f = [&](double, const PushState& s) { return model.derivative(s, v, phi); };
  AdaptiveIntegrator integ;
  PushState s(start(0), start(1), start(2), 0.0);
  AtomicFile file(out);
  file.stream() << "t,x,y,theta,omega\n";
  const long n = std::lround(duration / dt);
  for (long k = 0; k <= n; ++k) {
    if (k > 0) integ.advance(f, (k - 1) * dt, s, k * dt);
    file.stream() << k * dt << ',' << s(0) << ',' << s(1) << ',' << s(2) << ',' << s(3) << '\n';
  }
  file.commit();
  return 0;
}

int runSteady(const std::vector<std::string>& args) {
  const Options o(
      args, {{"body", true}, {"contact", true}, {"speed", true}, {"angle", true}, {"help", false}});
  if (o.has("help")) {
    std::cout << kSteadyHelp;
    return 0;
  }
  const Body body = loadBody(o);
  const double v = o.number("speed");
  requirePositive("speed", v);
  requireRange("speed", v, kMinSpeed, kMaxSpeed, "m/s");
  const double phi = o.number("angle");
  const SteadyState s = steadyState(body, v, phi);
  std::cout.precision(10);
  std::cout << "{\"omega_dynamic\": " << s.omega_dynamic
            << ", \"omega_quasi_static\": " << s.omega_quasi_static
            << ", \"settling_time\": " << s.settling_time << "}\n";
  return 0;
}

}  // namespace cli
}  // namespace point_push
