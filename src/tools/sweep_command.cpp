// point_push sweep-study: the laser's sweep skew while the robot turns, with and without the
// tracker's de-skew (campaign/sweep_study.h).
#include <iostream>

#include "cli.h"
#include "commands.h"
#include "point_push/campaign/sweep_study.h"

namespace point_push {
namespace cli {
namespace {

const char* kSweepHelp =
    "usage: point_push sweep-study --body B.yaml --world W.yaml [--rates R1,R2,..]\n"
    "                              [--distance D] [--swing A] [--duration T] [--seed S]\n"
    "\n"
    "The robot turns in place in the MuJoCo world, on and on or back and forth (--swing)\n"
    "across the box at rest, while the simulated laser sweeps (its beams one after the other,\n"
    "one mirror turn per scan, whatever the world file's laser.sweep says) and the box tracker\n"
    "follows the box. For each turn rate it runs twice on the same scans: without the laser's\n"
    "motion and with it (the tracker de-skews and follows the laser's motion, as the node does\n"
    "from tf). Each tracked pose is placed in odom through the laser's pose at the scan's stamp\n"
    "and scored against the world's ground truth. One JSON line per run:\n"
    "{\"turn_rate\": .., \"deskew\": .., \"laser\": .., \"scans\": .., \"tracked\": ..,\n"
    " \"centre_error\": [median, p95, max], \"heading_error_deg\": [median, p95, max],\n"
    " \"measured\": .., \"measured_centre_error\": [..], \"measured_heading_error_deg\": [..]}\n"
    "centre_error and heading_error_deg are the tracker's poses (what the node publishes);\n"
    "measured_* the box found in each scan alone, before the tracker's filter.\n"
    "\n"
    "  --rates R1,R2,..  [rad/s] commanded turn rates (default 0.5,1)\n"
    "  --distance D      [m] the box ahead of the laser (default 1)\n"
    "  --swing A         [rad] the turn reverses this far either side of the box; 0 (the\n"
    "                    default): it turns on and on, the box in view for part of each turn\n"
    "  --duration T      [s] simulated per run (default 20; the first second is not scored)\n"
    "  --seed S          the laser noise's seed (default: the world file's)\n";

}  // namespace

int runSweepStudyCommand(const std::vector<std::string>& args) {
  const Options o(args, {{"body", true},
                         {"world", true},
                         {"rates", true},
                         {"distance", true},
                         {"swing", true},
                         {"duration", true},
                         {"seed", true},
                         {"help", false}});
  if (o.has("help")) {
    std::cout << kSweepHelp;
    return 0;
  }
  const Body body = Body::fromYamlFile(o.text("body"));
  WorldConfig world = WorldConfig::fromYamlFile(o.text("world"));
  if (const auto seed = optionalSeed(o)) world.seed = *seed;
  const std::vector<double> rates =
      o.optionalNumbers("rates").value_or(std::vector<double>{0.5, 1.0});
  SweepStudyParams p;
  p.distance = o.optionalNumber("distance").value_or(p.distance);
  p.swing = o.optionalNumber("swing").value_or(p.swing);
  p.duration = o.optionalNumber("duration").value_or(p.duration);
  for (const double rate : rates) {
    p.turn_rate = rate;
    if (const std::string bad = p.validate(); !bad.empty()) throw UsageError("--" + bad);
  }
  constexpr double kDeg = 180.0 / M_PI;
  for (const double rate : rates) {
    for (const bool deskew : {false, true}) {
      p.turn_rate = rate;
      p.deskew = deskew;
      std::cerr << "sweep-study: " << rate << " rad/s, " << (deskew ? "de-skewed" : "as swept")
                << " ...\n";
      const SweepStudyResult r = runSweepStudy(body, world, p);
      auto list = [](const ErrorSpread& e, double k) {
        return "[" + jsonNumber(k * e.median) + ", " + jsonNumber(k * e.p95) + ", " +
               jsonNumber(k * e.max) + "]";
      };
      std::cout << "{\"turn_rate\": " << jsonNumber(rate)
                << ", \"deskew\": " << (deskew ? "true" : "false")
                << ", \"laser\": " << jsonString(world.laser.spec.model)
                << ", \"scans\": " << r.scans << ", \"tracked\": " << r.tracked
                << ", \"centre_error\": " << list(r.centre, 1.0)
                << ", \"heading_error_deg\": " << list(r.heading, kDeg)
                << ", \"measured\": " << r.measured
                << ", \"measured_centre_error\": " << list(r.measured_centre, 1.0)
                << ", \"measured_heading_error_deg\": " << list(r.measured_heading, kDeg) << "}"
                << std::endl;
    }
  }
  return 0;
}

}  // namespace cli
}  // namespace point_push
