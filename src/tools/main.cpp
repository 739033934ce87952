// point_push: the command-line face of the core library (simulate, steady, reproduce).
#include <iostream>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

#include "cli.h"
#include "commands.h"
#include "point_push/util/error.h"

namespace {

const char* kUsage =
    "usage: point_push <command> [options]   (SI units: m, s, rad, kg)\n"
    "\n"
    "commands:\n"
    "  simulate    push a body at constant speed and angle, or along a logged pusher path -> CSV\n"
    "  steady      steady-state angular velocity, dynamic and quasi-static, and settling time -> "
    "JSON\n"
    "  plan        near time-optimal pushing plan to a goal pose (Ipopt) -> JSON\n"
    "  build-table plans from a grid of starts -> a feedback table file (thesis ch. 4)\n"
    "  table-info  check a feedback table file and print what it was built for -> JSON\n"
    "  push        closed-loop (or open-loop) push on the model with a feedback table -> JSON + "
    "CSV\n"
    "  world-push  one push in the MuJoCo world with the laser tracker and a pushing law -> JSON\n"
    "  campaign    randomized pushes in the MuJoCo world: the delivery rate -> JSON lines\n"
    "  sweep-study the laser sweep's skew on the tracked box while the robot turns, with and\n"
    "              without de-skew -> JSON lines\n"
    "  identify    a body's support friction fitted to a logged push (Ceres) -> body YAML + JSON\n"
    "  track       the laser box tracker on the LaserScans of a bag (no ROS master) -> CSV\n"
    "  stable-map  stable pushing regions around a box pushed by a round robot -> CSV + PNG\n"
    "  fence       equilibria and stable regions of pushing with a curved fence (Sec. 2.3) -> "
    "JSON\n"
    "  reproduce   recompute the thesis's figures (case-study-1, curved-fence, planning, control)\n"
    "              -> CSV + PNG\n"
    "\n"
    "'point_push <command> --help' describes each command's options.\n";

// One line on stderr, whatever the message holds.
int report(const std::string& command, const std::string& what) {
  std::string line = what;
  for (char& c : line)
    if (c == '\n' || c == '\r') c = ' ';
  std::cerr << "point_push " << command << ": " << line << "\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace point_push;
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h") {
    std::cout << kUsage;
    return argc < 2 ? 2 : 0;
  }
  const std::string command = argv[1];
  const std::vector<std::string> args(argv + 2, argv + argc);
  try {
    if (command == "simulate") return cli::runSimulate(args);
    if (command == "steady") return cli::runSteady(args);
    if (command == "reproduce") return cli::runReproduce(args);
    if (command == "fence") return cli::runFence(args);
    if (command == "stable-map") return cli::runStableMap(args);
    if (command == "plan") return cli::runPlan(args);
    if (command == "build-table") return cli::runBuildTable(args);
    if (command == "table-info") return cli::runTableInfo(args);
    if (command == "push") return cli::runPush(args);
    if (command == "track") return cli::runTrack(args);
    if (command == "world-push") return cli::runWorldPush(args);
    if (command == "campaign") return cli::runCampaign(args);
    if (command == "sweep-study") return cli::runSweepStudyCommand(args);
    if (command == "identify") return cli::runIdentify(args);
    std::cerr << "point_push: unknown command '" << command << "' (see point_push --help)\n";
    return 2;
  } catch (
      const Error& e) {  // util/error.h: every input or computation error of the core and the CLI
    return report(command, e.what());
  } catch (const std::bad_alloc&) {
    return report(command, "out of memory (an input too large for this machine)");
  } catch (const std::exception& e) {
    // What the input made the computation fail with (e.g. the adaptive integrator's step size
    // underflow on a stiff body): still one line and exit code 2, never an abort.
    return report(command, std::string("failed: ") + e.what());
  } catch (...) {
    return report(command, "failed with an unknown error");
  }
}
