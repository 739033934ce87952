// The subcommands of the point_push tool. Each returns the process exit code; user errors are
// thrown as cli::UsageError (or the core's BodyError / PathError) and reported by main().
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "point_push/control/feedback_table.h"
#include "point_push/control/law_factory.h"
#include "point_push/control/push_supervisor.h"
#include "point_push/mechanics/friction_disturbance.h"
#include "point_push/sim/world.h"

namespace point_push {
namespace cli {

int runSimulate(const std::vector<std::string>& args);
int runSteady(const std::vector<std::string>& args);
int runReproduce(const std::vector<std::string>& args);
int runFence(const std::vector<std::string>& args);
/// The alpha(rho) figures of Sec. 2.3 (Figs. 2.6-2.14) as CSV into dir (fence_command.cpp).
void writeFenceFigures(const std::string& dir);
int runStableMap(const std::vector<std::string>& args);
int runPlan(const std::vector<std::string>& args);
/// `reproduce control`: the closed-loop studies of ch. 4 into dir (control_figures.cpp); builds the
/// default table unless table_file names one; `comparisons`: also the replanned and informed-plan
/// runs in the disturbance studies.
int reproduceControl(const std::string& dir, const std::string& table_file, bool comparisons,
                     bool plots);
int runBuildTable(const std::vector<std::string>& args);
int runTableInfo(const std::vector<std::string>& args);
int runPush(const std::vector<std::string>& args);
int runTrack(const std::vector<std::string>& args);
int runWorldPush(const std::vector<std::string>& args);
int runCampaign(const std::vector<std::string>& args);
int runSweepStudyCommand(const std::vector<std::string>& args);
int runIdentify(const std::vector<std::string>& args);
class Options;
/// What world-push and campaign read alike (world_command.cpp): --body, --table (checked against
/// the body), --world, --seed (a whole number >= 0), --law, and the controller node's re-planner
/// over the body. Throws UsageError (or the core's errors) naming what is wrong.
struct WorldRunInputs {
  Body body;
  FeedbackTable table;
  WorldConfig world;
  std::optional<std::uint64_t> seed;
  LawSettings law;  ///< deterministic: solved inside the tick, no wall-clock limit
  PushPlanner planner;
};
WorldRunInputs readWorldRunInputs(const Options& o);
/// --seed, the laser noise's seed: a whole number >= 0 (UsageError otherwise), or nullopt.
std::optional<std::uint64_t> optionalSeed(const Options& o);
/// The supervisor as the controller node's defaults, with --near-miss-loops (a whole number in
/// [0, 100]); throws UsageError.
SupervisorParams readSupervisorParams(const Options& o);
/// --support-friction-scale's I:F[@T0-T1],... (control_command.cpp); throws UsageError.
std::vector<FrictionDisturbance> parseDisturbances(const std::string& text);
/// `reproduce planning`: Figs. 3.3-3.6, 3.8, 3.12 and Tables 3.1-3.7 into dir
/// (planning_figures.cpp).
int reproducePlanning(const std::string& dir, bool plots);
/// `reproduce curved-fence`: Figs. 2.6-2.17, 2.28-2.29 and a Fig. 2.32-like study into dir.
int reproduceCurvedFence(const std::string& dir, bool plots);
/// Runs /usr/bin/python3 on scripts/<script> with dir; false (after a message) if it fails.
bool runPlotScript(const std::string& script, const std::string& dir);

}  // namespace cli
}  // namespace point_push
