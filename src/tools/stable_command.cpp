// point_push stable-map, and the dynamic half of `reproduce curved-fence` (Figs. 2.15-2.17,
// 2.28-2.29 and a Fig. 2.32-like study): pushes with the rolling-contact model.
#include <cmath>
#include <iostream>
#include <limits>
#include <sstream>

#include "cli.h"
#include "commands.h"
#include "point_push/mechanics/stable_regions.h"

namespace point_push {
namespace cli {
namespace {

const char* kStableMapHelp =
    "usage: point_push stable-map --body B.yaml --pusher-radius R --out DIR [--speed V]\n"
    "                             [--distance D] [--points-per-side N] [--contact-friction MU]\n"
    "\n"
    "Samples pushing points around the whole perimeter of the box (cell centres, N per face),\n"
    "pushes straight ahead from each with a round robot of radius R with the rolling-contact "
    "model,\n"
    "and classifies each point: stable if the push settles (the rolling angle changes by less "
    "than\n"
    "0.005 rad, or by less than half its first 10 %'s change, over the last 10 % of the distance)\n"
    "undisturbed and from +-0.05 rad, with the largest\n"
    "disturbance (0.05 .. 0.5 rad, rolled without slip, both signs) that still settles (thesis\n"
    "Sec. 2.5, Figs. 2.28-2.29). Writes DIR/stable_map.csv and DIR/stable_map.png.\n"
    "\n"
    "  --body B.yaml            body description (config/box.yaml); its contact field is not used\n"
    "  --pusher-radius R        robot radius [m] > 0 (a Turtlebot: 0.165)\n"
    "  --speed V                robot speed [m/s] > 0 (default 0.1)\n"
    "  --distance D             distance pushed per trial [m] > 0 (default 4)\n"
    "  --points-per-side N      pushing points per face, 1..200 (default 13; odd samples the "
    "middle)\n"
    "  --contact-friction MU    robot-box friction >= 0 or 'inf' (default inf: perfectly rough)\n"
    "  --out DIR                output directory (created)\n";

const std::vector<double> kDisturbances = {0.05, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5};  // [rad]

void writeMapHeader(std::ostream& os) {
  os << "series,face,box_x,box_y,perimeter_position,stable,tolerance,fc_x,fc_y,half_x,half_y\n";
}

// Points in the box's geometric frame (footprint centre at the origin), for plotting.
void writeMapRows(std::ostream& os, const std::string& label, const Body& body,
                  const std::vector<PerimeterPoint>& points) {
  const Eigen::Vector2d c = body.footprintCentre();
  const Eigen::Vector2d fc = body.frictionCentre() - c;
  for (const auto& p : points)
    os << label << ',' << p.face << ',' << csvNumber(p.contact.x() - c.x(), 8) << ','
       << csvNumber(p.contact.y() - c.y(), 8) << ',' << csvNumber(p.perimeter_position, 8) << ','
       << (p.stable ? 1 : 0) << ',' << csvNumber(p.tolerance, 8) << ',' << csvNumber(fc.x(), 8)
       << ',' << csvNumber(fc.y(), 8) << ',' << csvNumber(body.footprint().x() / 2, 8) << ','
       << csvNumber(body.footprint().y() / 2, 8) << '\n';
}

std::vector<PerimeterPoint> mapWithProgress(const Body& body, const StableMapParams& params,
                                            const std::string& what) {
  return stableRegionMap(body, params, [&](int done, int total) {
    if (done % 13 == 0 || done == total)
      std::cerr << "  " << what << ": " << done << "/" << total << " points\r";
    if (done == total) std::cerr << "\n";
  });
}

}  // namespace

int runStableMap(const std::vector<std::string>& args) {
  const Options o(args, {{"body", true},
                         {"pusher-radius", true},
                         {"speed", true},
                         {"distance", true},
                         {"points-per-side", true},
                         {"contact-friction", true},
                         {"out", true},
                         {"help", false}});
  if (o.has("help")) {
    std::cout << kStableMapHelp;
    return 0;
  }
  const Body body = Body::fromYamlFile(o.text("body"));
  StableMapParams params;
  params.disturbances = kDisturbances;
  params.trial.pusher_radius = o.number("pusher-radius");
  requirePositive("pusher-radius", params.trial.pusher_radius);
  params.trial.speed = o.optionalNumber("speed").value_or(0.1);
  requirePositive("speed", params.trial.speed);
  params.trial.distance = o.optionalNumber("distance").value_or(4.0);
  requirePositive("distance", params.trial.distance);
  params.trial.contact_friction =
      o.optionalNumber("contact-friction", true).value_or(std::numeric_limits<double>::infinity());
  requireNonNegative("contact-friction", params.trial.contact_friction);
  const double n = o.optionalNumber("points-per-side").value_or(13);
  if (n != std::floor(n) || n < 1 || n > 200)
    throw UsageError("--points-per-side: must be a whole number 1..200");
  params.points_per_side = static_cast<int>(n);
  const std::string dir = o.text("out");
  makeDirectory(dir);
  const auto points = mapWithProgress(body, params, "stable map");
  AtomicFile f(dir + "/stable_map.csv");
  writeMapHeader(f.stream());
  writeMapRows(f.stream(), "r=" + csvNumber(params.trial.pusher_radius, 8) + " m", body, points);
  f.commit();
  if (!runPlotScript("plot_stable.py", dir)) return 1;
  std::cerr << "map: " << dir << "/stable_map.csv, " << dir << "/stable_map.png\n";
  return 0;
}

int reproduceCurvedFence(const std::string& dir, bool plots) {
  std::cerr << "[1/5] Figs. 2.6-2.14: alpha(rho) stability curves\n";
  writeFenceFigures(dir);

  std::cerr << "[2/5] Figs. 2.15-2.17: rolling pushes at 0.5, 1.5, 2.5 m/s\n";
  {
    // Default box pushed mid-face by a 0.2 m robot from a 0.45 rad rolled disturbance: the
    // overshoot past the equilibrium grows with speed (Sec. 2.3, "dynamic forces").
    const Body box = Body::thesisBox(Eigen::Vector2d::Zero());
    AtomicFile f(dir + "/fig2_15_17.csv");
    f.stream() << "series,distance,rho\n";
    for (double v : {0.5, 1.5, 2.5}) {
      PushTrialParams p;
      p.pusher_radius = 0.2;
      p.speed = v;
      p.distance = 4.0;
      p.sample_interval = 0.01;
      for (const auto& r : straightPushTrial(box, p, 0.45).rho)
        f.stream() << "v=" << csvNumber(v, 8) << " m/s," << csvNumber(r.x(), 8) << ','
                   << csvNumber(r.y(), 8) << '\n';
    }
    f.commit();
  }

  StableMapParams params;
  params.disturbances = kDisturbances;
  std::cerr << "[3/5] Fig. 2.28: stable regions for robot radii 0.125-0.275 m\n";
  {
    // Friction centre 5 cm left of the middle: the -x face is the closest (0.10 m).
    const Body box = Body::thesisBox({-0.05, 0.0});
    AtomicFile f(dir + "/fig2_28.csv");
    writeMapHeader(f.stream());
    for (double r : {0.125, 0.175, 0.225, 0.275}) {
      params.trial.pusher_radius = r;
      writeMapRows(f.stream(), "r=" + csvNumber(r, 8) + " m", box,
                   mapWithProgress(box, params, "r = " + csvNumber(r, 8) + " m"));
    }
    f.commit();
  }
  std::cerr << "[4/5] Fig. 2.29: stable regions for four friction centres, 0.175 m robot\n";
  {
    AtomicFile f(dir + "/fig2_29.csv");
    writeMapHeader(f.stream());
    params.trial.pusher_radius = 0.175;
    const std::pair<const char*, Eigen::Vector2d> centres[] = {{"upper left", {-0.05, 0.05}},
                                                               {"centre left", {-0.05, 0.0}},
                                                               {"lower left", {-0.05, -0.05}},
                                                               {"centre", {0.0, 0.0}}};
    for (const auto& [label, com] : centres) {
      const Body box = Body::thesisBox(com);
      writeMapRows(f.stream(), label, box, mapWithProgress(box, params, label));
    }
    f.commit();
  }
  std::cerr << "[5/5] Fig. 2.32-like: 0.165 m robot, 2 m at 0.1 m/s, friction centre 50-200 mm\n";
  {
    AtomicFile f(dir + "/fig2_32.csv");
    f.stream() << "series,disturbance,distance,rho,end\n";
    PushTrialParams p;
    p.pusher_radius = 0.165;
    p.speed = 0.1;
    p.distance = 2.0;
    for (double d : {0.05, 0.10, 0.15, 0.20}) {
      // Friction centre d in front of the middle of the pushed (-x) face.
      const Body box = Body::thesisBox({d - 0.15, 0.0});
      for (double delta : {0.0, 0.15, 0.3}) {
        const PushTrial t = straightPushTrial(box, p, delta);
        for (size_t i = 0; i < t.rho.size(); ++i)
          f.stream() << "fc " << csvNumber(1000 * d, 8) << " mm," << csvNumber(delta, 8) << ','
                     << csvNumber(t.rho[i].x(), 8) << ',' << csvNumber(t.rho[i].y(), 8) << ','
                     << (i + 1 == t.rho.size() && !t.end_reason.empty() ? "lost" : "") << '\n';
      }
    }
    f.commit();
  }
  if (!plots) return 0;
  if (!runPlotScript("plot_fence.py", dir) || !runPlotScript("plot_stable.py", dir)) return 1;
  std::cerr << "figures: " << dir << "/fig2_*.png\n";
  return 0;
}

}  // namespace cli
}  // namespace point_push
