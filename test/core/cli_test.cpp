// The point_push command-line tool, run as a user would: outputs, --help, and bad input (one clear
// line on stderr naming what is wrong, exit code 2, no partial output file).
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "point_push/mechanics/steady_state.h"
#include "table_file_edit.h"

namespace fs = std::filesystem;

namespace {

const std::string kBox = std::string(POINT_PUSH_SOURCE_DIR) + "/config/box.yaml";

struct CliRun {
  int code;
  std::string out, err;
};

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

CliRun run(const std::string& args) {
  const std::string dir = ::testing::TempDir();
  // Under `timeout`: a run that hangs (as /dev/zero and a 1e300 fence range once did) fails its
  // test instead of stalling the suite; 600 s is far above the slowest run here.
  const std::string cmd = "timeout -s KILL 600 " + std::string(POINT_PUSH_CLI) + " " + args + " >" +
                          dir + "cli_out.txt 2>" + dir + "cli_err.txt";
  const int status = std::system(cmd.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(dir + "cli_out.txt"),
          slurp(dir + "cli_err.txt")};
}

std::string temp(const std::string& name) { return ::testing::TempDir() + name; }

std::string writeTemp(const std::string& name, const std::string& text) {
  std::ofstream(temp(name)) << text;
  return temp(name);
}

// One line on stderr containing `needle`, exit code 2, and no output file left behind.
void expectUserError(const std::string& args, const std::string& needle,
                     const std::string& out_file = "") {
  if (!out_file.empty()) fs::remove(out_file);
  const CliRun r = run(args);
  EXPECT_EQ(r.code, 2) << args;
  EXPECT_NE(r.err.find(needle), std::string::npos) << args << "\nstderr: " << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  if (!out_file.empty()) {
    EXPECT_FALSE(fs::exists(out_file)) << args;
    EXPECT_FALSE(fs::exists(out_file + ".partial")) << args;
  }
}

double jsonNumber(const std::string& json, const std::string& key) {
  const size_t at = json.find("\"" + key + "\":");
  if (at == std::string::npos) throw std::runtime_error("no key " + key + " in " + json);
  return std::stod(json.substr(at + key.size() + 3));
}

// A JSON line's "key": [x, y].
Eigen::Vector2d jsonPair(const std::string& json, const std::string& key) {
  const size_t at = json.find("\"" + key + "\": [");
  if (at == std::string::npos) throw std::runtime_error("no pair " + key + " in " + json);
  const std::string rest = json.substr(at + key.size() + 5);
  return {std::stod(rest), std::stod(rest.substr(rest.find(',') + 1))};
}

}  // namespace

TEST(Cli, SimulateWritesTheTrajectory) {
  const std::string out = temp("traj.csv");
  const CliRun r = run("simulate --body " + kBox +
                       " --speed 0.2 --angle 0.5 --duration 2 --dt 0.1 --out " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(out);
  std::string header, line;
  std::getline(in, header);
  EXPECT_EQ(header, "t,x,y,theta,omega");
  int rows = 0;
  while (std::getline(in, line)) ++rows;
  EXPECT_EQ(rows, 21);
  // With contact friction the contact columns appear.
  ASSERT_EQ(run("simulate --body " + kBox +
                " --speed 0.2 --angle 0.1 --duration 1 --contact-friction 0.5 --out " + out)
                .code,
            0);
  std::ifstream in2(out);
  std::getline(in2, header);
  EXPECT_EQ(header, "t,x,y,theta,omega,contact_x,contact_y,mode");
}

TEST(Cli, SimulateReplaysAPusherPath) {
  const std::string path = writeTemp("path.csv", "t,x,y\n0,-0.2,0\n1,0,0.01\n2,0.2,0.03\n");
  const std::string out = temp("replay.csv");
  const CliRun r = run("simulate --body " + kBox + " --pusher-path " + path +
                       " --pusher-radius 0.05 --contact-friction 0.5 --dt 0.5 --out " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string csv = slurp(out);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "t,x,y,theta,omega,contact_x,contact_y,mode");
  EXPECT_NE(csv.find("\n2,"), std::string::npos) << csv;  // ran to the end of the path
}

// A real log's tip starts a fraction of a millimetre inside the face (motion capture): within
// --penetration-tolerance (default 1 mm) it is taken as touching and reported, the body moved out
// along the face's normal (the back face's, -x: 0.5 mm towards +x); 5 mm is refused, naming the
// penetration and the time, and nothing is written.
TEST(Cli, SimulateAcceptsASmallInitialPenetration) {
  // config/box.yaml: back face at x = -0.15; a 5 mm tip touches with its centre at x = -0.155.
  const std::string path =
      writeTemp("pen.csv", "t,x,y\n2,-0.1545,0\n3,-0.1045,0\n3,-0.1045,0\n4,-0.0545,0\n");
  const std::string out = temp("pen_out.csv");
  const CliRun r = run("simulate --body " + kBox + " --pusher-path " + path +
                       " --pusher-radius 0.005 --contact-friction 0.5 --out " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NEAR(jsonNumber(r.out, "initial_penetration"), 0.0005, 1e-9) << r.out;
  EXPECT_EQ(jsonNumber(r.out, "initial_penetration_time"), 2.0);
  EXPECT_NE(r.out.find("\"body_shift\": [0.0005, 0]"), std::string::npos) << r.out;
  EXPECT_EQ(jsonNumber(r.out, "duplicates"), 1.0);
  EXPECT_NE(r.err.find("0.0005 m inside the body at t = 2 s"), std::string::npos) << r.err;
  // The box was pushed: 0.1 m in 2 s (the tip's travel), within 1 mm (the contact's slide).
  const std::string csv = slurp(out);
  const std::string last = csv.substr(csv.rfind('\n', csv.size() - 2) + 1);
  EXPECT_NEAR(std::stod(last.substr(last.find(',') + 1)), 0.1005, 1e-3) << last;

  const std::string deep = writeTemp("deep.csv", "t,x,y\n2,-0.15,0\n3,-0.1,0\n");
  const std::string none = temp("deep_out.csv");
  expectUserError(
      "simulate --body " + kBox + " --pusher-path " + deep + " --pusher-radius 0.005 --out " + none,
      "penetration 0.005 m at t = 2 s", none);
  expectUserError("simulate --body " + kBox + " --pusher-path " + path +
                      " --pusher-radius 0.005 --penetration-tolerance 0.0001 --out " + none,
                  "penetration 0.0005 m at t = 2 s", none);
  expectUserError("simulate --body " + kBox + " --pusher-path " + path +
                      " --penetration-tolerance -1 --out " + none,
                  "--penetration-tolerance", none);
}

// steady prints the library's numbers (10 significant digits are printed: 1e-8 relative).
TEST(Cli, SteadyPrintsJson) {
  const CliRun r = run("steady --body " + kBox + " --speed 0.5 --angle 0.5");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto s = point_push::steadyState(point_push::Body::fromYamlFile(kBox), 0.5, 0.5);
  EXPECT_NEAR(jsonNumber(r.out, "omega_dynamic"), s.omega_dynamic,
              1e-8 * std::abs(s.omega_dynamic));
  EXPECT_NEAR(jsonNumber(r.out, "omega_quasi_static"), s.omega_quasi_static,
              1e-8 * std::abs(s.omega_quasi_static));
  EXPECT_NEAR(jsonNumber(r.out, "settling_time"), s.settling_time, 1e-8 * s.settling_time);
}

// identify on a push the model itself made (simulate --pusher-path with a body whose friction is
// heavier toward +x, +y): it writes a body file that simulate reads, and its JSON says the centre
// of friction moved that way (how close it comes is measured in identify_test).
TEST(Cli, IdentifyFitsALoggedPush) {
  const std::string hidden =
      writeTemp("hidden.yaml",
                "mass: 2\ninertia: 0.03\nfootprint: [0.3, 0.3]\ncontact: [-0.15, 0]\nsupports:\n"
                "  - {x: 0.15, y: 0.15, mu: 0.5}\n  - {x: -0.15, y: 0.15, mu: 0.3}\n"
                "  - {x: -0.15, y: -0.15, mu: 0.2}\n  - {x: 0.15, y: -0.15, mu: 0.3}\n");
  std::ostringstream tip;
  tip << "t,x,y\n";
  for (int k = 0; k <= 60; ++k)
    tip << 0.1 * k << ',' << -0.16 + 0.01 * k << ',' << 0.02 * std::sin(0.5 * k * 0.1) << '\n';
  const std::string tip_file = writeTemp("id_tip.csv", tip.str());
  const std::string traj = temp("id_traj.csv");
  ASSERT_EQ(run("simulate --body " + hidden + " --pusher-path " + tip_file +
                " --pusher-radius 0.01 --contact-friction 0.5 --dt 0.02 --out " + traj)
                .code,
            0);
  // simulate's t,x,y,theta,... -> identify's t,x,y,theta.
  std::ifstream in(traj);
  std::ostringstream poses;
  std::string line;
  std::getline(in, line);
  poses << "t,x,y,theta\n";
  while (std::getline(in, line)) {
    size_t cut = 0;
    for (int c = 0; c < 4; ++c) cut = line.find(',', cut) + 1;
    poses << line.substr(0, cut - 1) << '\n';
  }
  const std::string pose_file = writeTemp("id_poses.csv", poses.str());
  const std::string out = temp("identified.yaml");
  fs::remove(out);
  const CliRun r = run("identify --body " + kBox + " --pusher-path " + tip_file + " --poses " +
                       pose_file + " --pusher-radius 0.01 --contact-friction 0.5 --out " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_GT(jsonNumber(r.out, "windows"), 3.0) << r.out;
  const size_t at = r.out.find("\"friction_centre\": [");
  ASSERT_NE(at, std::string::npos) << r.out;
  EXPECT_GT(std::stod(r.out.substr(at + 20)), 0.01) << r.out;  // toward the heavier +x side
  EXPECT_NE(r.err.find("identify: iteration"), std::string::npos) << r.err;  // progress
  EXPECT_EQ(
      run("simulate --body " + out + " --speed 0.1 --angle 0 --duration 0.1 --out " + traj).code,
      0);

  // Bad input: exit 2, one line naming it, nothing written.
  const std::string base = "identify --body " + kBox + " --pusher-radius 0.01 --out " + out;
  const std::string unsorted =
      writeTemp("id_unsorted.csv", "t,x,y,theta\n0,0,0,0\n1,0.1,0,0\n0.5,0.2,0,0\n");
  expectUserError(base + " --pusher-path " + tip_file + " --poses " + unsorted, "out of time order",
                  out);
  const std::string nan = writeTemp("id_nan.csv", "t,x,y,theta\n0,0,0,0\n1,nan,0,0\n");
  expectUserError(base + " --pusher-path " + tip_file + " --poses " + nan, "not finite", out);
  const std::string later = writeTemp("id_later.csv", "t,x,y,theta\n100,0,0,0\n101,0.1,0,0\n");
  expectUserError(base + " --pusher-path " + tip_file + " --poses " + later, "do not overlap", out);
  const std::string bare = writeTemp(
      "id_bare.yaml", "mass: 2\ninertia: 0.03\nfootprint: [0.3, 0.3]\ncontact: [-0.15, 0]\n");
  expectUserError("identify --body " + bare + " --pusher-path " + tip_file + " --poses " +
                      pose_file + " --out " + out,
                  "supports", out);
  expectUserError(base + " --pusher-path " + tip_file + "," + tip_file + " --poses " + pose_file,
                  "one pose log per pusher log", out);
  expectUserError(base + " --pusher-path " + tip_file + " --poses " + pose_file + " --holdout 1",
                  "--holdout", out);
}

// identify --bag on a push the system recorded (bags/sim_push.bag, launch/record_push_bag.launch):
// the box's poses from a topic, the tip from tf; one short push on one face tells the centre of
// friction along the push poorly, and its sigma says so (doc/mechanics.md).
TEST(Cli, IdentifyReadsARecordedBag) {
  const std::string bag = std::string(POINT_PUSH_SOURCE_DIR) + "/bags/sim_push.bag";
  const std::string out = temp("bag_identified.yaml");
  fs::remove(out);
  const std::string base = "identify --body " + kBox + " --bag " + bag +
                           " --pusher-radius 0.01 --contact-friction 0.5"
                           " --penetration-tolerance 0.01 --max-iterations 3 --out " +
                           out;
  const CliRun r = run(base + " --box-topic /ground_truth/box_pose");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_GT(jsonNumber(r.out, "windows"), 5.0) << r.out;
  EXPECT_TRUE(fs::exists(out));
  const CliRun tracked = run(base);  // the tracker's box_state, the default
  ASSERT_EQ(tracked.code, 0) << tracked.err;
  EXPECT_GT(jsonNumber(tracked.out, "windows"), 5.0) << tracked.out;

  expectUserError(base + " --box-topic /nothing", "no messages on topic /nothing", out);
  expectUserError(base + " --box-topic /cmd_vel", "geometry_msgs/Twist", out);
  expectUserError(base + " --frame map", "fewer than 2 poses", out);
  expectUserError(base + " --poses x.csv", "--poses does not go with --bag", out);
  const std::string notabag = writeTemp("notabag.bag", "hello");
  expectUserError("identify --body " + kBox + " --bag " + notabag + " --out " + out,
                  "cannot be read as a bag", out);
}

// Issue 18's bag route: two pushes of config/hidden_box.yaml (a box the controller does not know)
// recorded by launch/record_push_bag.launch through scripts/identify_bag_study.sh (bags/README.md),
// the box from the tracker's box_state, the tip from tf. The criteria: the held-out windows
// (the last 30 % of each push) predicted at least 2x better than by the nominal body, in position
// and in heading, and the centre of friction within 1 cm of the truth, with the tracker's noise.
TEST(Cli, IdentifyFindsTheHiddenBoxInRecordedBags) {
  const std::string bags = std::string(POINT_PUSH_SOURCE_DIR) + "/bags/hidden_push_first.bag," +
                           POINT_PUSH_SOURCE_DIR + "/bags/hidden_push_turned.bag";
  const std::string out = temp("hidden_identified.yaml");
  fs::remove(out);
  const CliRun r = run("identify --body " + kBox + " --bag " + bags +
                       " --tip-frame pusher_tip --pusher-radius 0.01 --contact-friction 0.5"
                       " --penetration-tolerance 0.01 --holdout 0.3 --out " +
                       out);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(out));
  // config/hidden_box.yaml's centre of friction about its footprint's centre (doc/mechanics.md).
  const Eigen::Vector2d truth(0.0458, 0.0448);
  const Eigen::Vector2d centre = jsonPair(r.out, "friction_centre");
  const Eigen::Vector2d before = jsonPair(r.out, "holdout_error_before");
  const Eigen::Vector2d after = jsonPair(r.out, "holdout_error_after");
  std::printf(
      "hidden box from bags: centre (%.4f, %.4f), held out %.2f mm / %.4f rad nominal, "
      "%.2f mm / %.4f rad identified\n",
      centre.x(), centre.y(), 1e3 * before.x(), before.y(), 1e3 * after.x(), after.y());
  EXPECT_LT((centre - truth).norm(), 0.01) << r.out;
  EXPECT_LT(after.x(), 0.5 * before.x()) << r.out;
  EXPECT_LT(after.y(), 0.5 * before.y()) << r.out;
}

TEST(Cli, HelpOnEverySubcommand) {
  for (const char* c : {"simulate", "steady", "reproduce", "world-push", "identify"}) {
    const CliRun r = run(std::string(c) + " --help");
    EXPECT_EQ(r.code, 0) << c;
    EXPECT_NE(r.out.find("usage: point_push " + std::string(c)), std::string::npos) << r.out;
  }
  EXPECT_EQ(run("--help").code, 0);
  EXPECT_EQ(run("").code, 2);
  expectUserError("fly", "unknown command");
}

TEST(Cli, BadInputIsRefusedClearly) {
  const std::string out = temp("bad.csv");
  const std::string base = "simulate --body " + kBox + " --angle 0.5 --duration 1 --out " + out;
  expectUserError(base, "--speed", out);
  expectUserError(base + " --speed -1", "--speed: must be > 0", out);
  expectUserError(base + " --speed nan", "--speed: must be a finite", out);
  expectUserError(base + " --speed fast", "not a number", out);
  expectUserError(base + " --speed 0.1 --start 1,2", "--start", out);
  expectUserError(base + " --speed 0.1 --colour red", "unknown option --colour", out);
  expectUserError(
      "simulate --body /nonexistent.yaml --speed 0.1 --angle 0 --duration 1 --out " + out,
      "cannot be read", out);
  const std::string neg =
      writeTemp("neg.yaml",
                "mass: -1\ninertia: 0.03\nfootprint: [0.3, 0.3]\ncontact: [-0.15, 0]\n"
                "supports: [{x: 0.1, y: 0.1, mu: 0.3}]\n");
  expectUserError("simulate --body " + neg + " --speed 0.1 --angle 0 --duration 1 --out " + out,
                  "mass", out);
  const std::string nosup =
      writeTemp("nosup.yaml",
                "mass: 1\ninertia: 0.03\nfootprint: [0.3, 0.3]\ncontact: [-0.15, 0]\n"
                "supports: []\n");
  expectUserError("steady --body " + nosup + " --speed 0.1 --angle 0", "supports");
  const std::string path = writeTemp("order.csv", "t,x,y\n0,-0.2,0\n1,0,0\n0.5,0.1,0\n");
  expectUserError("simulate --body " + kBox + " --pusher-path " + path + " --out " + out,
                  ":4:", out);
  expectUserError("simulate --body " + kBox + " --pusher-path " + path + " --speed 1 --out " + out,
                  "does not go with --pusher-path", out);
  expectUserError("simulate --body " + kBox +
                      " --speed 0.1 --angle 0 --duration 1 --out /nonexistent/dir/x.csv",
                  "cannot be written");
  expectUserError("reproduce case-study-9 --out " + temp("cs"), "case-study-1");
}

// fence: the JSON carries every equilibrium, with a region for the stable ones (Fig. 2.6 numbers:
// the analysis itself is tested in fence_stability_test.cpp; 1e-6 here is the printing).
TEST(Cli, FencePrintsTheEquilibria) {
  const CliRun r =
      run("fence --pusher-radius 0.5 --object-radius 0.2 --fc-radius 0.1 --fc-angle "
          "3.141592653589793 --range -1,1");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '{'), 4) << r.out;  // the object + 3 equilibria
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1);
  EXPECT_NE(r.out.find("\"stable\": true"), std::string::npos);
  EXPECT_NEAR(jsonNumber(r.out, "tolerance"), 0.5103, 1e-3);
  const CliRun flat =
      run("fence --flat-face --pusher-radius 0.5 --fc-normal 0.7 --fc-tangent 0 --range -1,1");
  ASSERT_EQ(flat.code, 0) << flat.err;
  EXPECT_EQ(flat.out.find("\"stable\": true"), std::string::npos) << flat.out;  // n_fc > r_pc
  expectUserError(
      "fence --pusher-radius 0.5 --object-radius 0.2 --fc-radius 0.1 --fc-angle 3 --range 1,-1",
      "range");
  expectUserError(
      "fence --pusher-radius 0.5 --object-radius 0.2 --fc-radius 0.1 --fc-angle nan --range -1,1",
      "--fc-angle");
  expectUserError("fence --flat-face --pusher-radius 0.5 --fc-normal 0.3 --range -1,1",
                  "--fc-tangent");
}

// stable-map on a coarse grid (one point per face, the middles): with a 0.25 m robot the default
// box is stable in the middle of every face; the CSV has a row per point.
TEST(Cli, StableMapWritesTheMap) {
  const std::string dir = temp("map");
  const CliRun r = run("stable-map --body " + kBox +
                       " --pusher-radius 0.25 --points-per-side 1 --distance 2 --out " + dir);
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(dir + "/stable_map.csv");
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line,
            "series,face,box_x,box_y,perimeter_position,stable,tolerance,fc_x,fc_y,half_x,half_y");
  int rows = 0, stable = 0;
  while (std::getline(in, line)) {
    ++rows;
    stable += line.find(",1,") != std::string::npos;
  }
  EXPECT_EQ(rows, 4);
  EXPECT_EQ(stable, 4);
  EXPECT_TRUE(fs::exists(dir + "/stable_map.png"));
  expectUserError("stable-map --body " + kBox + " --pusher-radius 0 --out " + dir,
                  "--pusher-radius");
  expectUserError(
      "stable-map --body " + kBox + " --pusher-radius 0.2 --points-per-side 2.5 --out " + dir,
      "--points-per-side");
  expectUserError("stable-map --body " + kBox + " --out " + dir, "--pusher-radius");
}

// reproduce writes every figure's data (plots are drawn by `make demo`; here --no-plots keeps the
// test independent of matplotlib's speed).
TEST(Cli, ReproduceWritesEveryFigure) {
  const std::string dir = temp("repro");
  ASSERT_EQ(run("reproduce case-study-1 --no-plots --out " + dir).code, 0);
  for (int f = 19; f <= 26; ++f)
    EXPECT_TRUE(fs::exists(dir + "/fig2_" + std::to_string(f) + ".csv")) << f;
  const CliRun r = run("reproduce curved-fence --no-plots --out " + dir);
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"fig2_6", "fig2_7", "fig2_8", "fig2_9", "fig2_11", "fig2_12", "fig2_13",
                        "fig2_14", "fig2_15_17", "fig2_28", "fig2_29", "fig2_32"})
    EXPECT_TRUE(fs::exists(dir + "/" + f + ".csv")) << f;
}

// plan: one JSON object with the plan; exit 0 when reached, 1 when unreachable (with the closest
// pose), 2 for bad input. The planning itself is tested in planner_test.cpp.
TEST(Cli, PlanPrintsOneJsonObject) {
  const std::string base = "plan --body " + kBox + " --start 0,0,0 --speed 0.1 ";
  const CliRun r = run(base + "--goal 1,0.3,0 --segments 6");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1);
  EXPECT_NE(r.out.find("\"success\": true"), std::string::npos);
  EXPECT_NEAR(jsonNumber(r.out, "final_time"), 11.0, 0.1);
  EXPECT_NE(r.out.find("\"path\": [["), std::string::npos);
  const CliRun nm = run(base + "--goal 1,0.3,0 --segments 3 --method nelder-mead");
  EXPECT_NE(nm.out.find("\"method\": \"nelder-mead\""), std::string::npos) << nm.out.substr(0, 200);
  const CliRun far = run(base + "--goal 1,0.1,-0.75 --segments 6 --max-time 20");
  EXPECT_EQ(far.code, 1) << far.err;
  EXPECT_NE(far.out.find("closest pose"), std::string::npos);
  expectUserError(base + "--goal 1,0.3 --segments 6", "--goal");
  expectUserError(base + "--goal 1,0.3,0 --segments 0", "--segments");
  expectUserError(base + "--goal 1,0.3,0 --segments 6 --max-angle 2", "--max-angle");
  expectUserError(base + "--goal 1,0.3,0 --segments 6 --method simplex", "--method");
  expectUserError("plan --body " + kBox + " --start 0,0,0 --speed -1 --goal 1,0,0 --segments 3",
                  "--speed");
  // A start already at the goal is reached with t_f = 0 (it was "not reached", exit 1).
  const CliRun here = run(base + "--goal 0,0,0 --segments 6");
  EXPECT_EQ(here.code, 0) << here.out.substr(0, 300);
  EXPECT_EQ(jsonNumber(here.out, "final_time"), 0.0);
  // Requests beyond the planner's limits (they tied it up for minutes): one line naming the field.
  expectUserError(base + "--goal 1e9,0,0 --segments 6", "goal.x");
  expectUserError(base + "--goal 100,100,0 --segments 6", "goal must be within");
  expectUserError(
      "plan --body " + kBox + " --start 0,0,1e300 --speed 0.1 --goal 1,0,0 --segments 6",
      "start.theta");
  expectUserError("plan --body " + kBox + " --start 0,0,0 --speed 0.001 --goal 1,0,0 --segments 6",
                  "speed");
  // The curved-fence variant: angular velocities (a straight goal: all 0, t_f 10 s; see
  // rolling_planner_test.cpp), and its refusals.
  const CliRun fence = run(base + "--goal 1,0,0 --segments 2 --robot-radius 0.2");
  ASSERT_EQ(fence.code, 0) << fence.err;
  EXPECT_NEAR(jsonNumber(fence.out, "final_time"), 10.0, 1e-3);
  EXPECT_NE(fence.out.find("\"angular_velocities\": ["), std::string::npos);
  EXPECT_NE(fence.out.find("\"robot_path\": [["), std::string::npos);
  expectUserError(base + "--goal 1,0,0 --segments 2 --robot-radius -0.2", "robot_radius");
  expectUserError(base + "--goal 1,0,0 --segments 2 --robot-radius 0.2 --max-angle 0.3",
                  "--max-angle");
}

// build-table on a small grid (two lines of 3 positions x 2 headings, mirrored: 2 x 9 plans),
// table-info on it, push with it; a corrupted table is refused with a message and exit code 2,
// never half-read.
TEST(Cli, FeedbackTableRoundTrip) {
  const std::string table = temp("small.table");
  fs::remove(table);
  const CliRun b = run("build-table --body " + kBox +
                       " --positions 3 --spacing 0.2 --orientations 2 --max-orientation 0.3 "
                       "--grid-x -1,-0.8 --out " +
                       table);
  ASSERT_EQ(b.code, 0) << b.err;
  EXPECT_NE(b.err.find("plans solved"), std::string::npos) << b.err;
  const CliRun info = run("table-info " + table);
  ASSERT_EQ(info.code, 0) << info.err;
  EXPECT_NEAR(jsonNumber(info.out, "speed"), 0.1, 1e-12);
  EXPECT_GT(jsonNumber(info.out, "samples"), 100);
  EXPECT_NE(info.out.find("x -1, -0.8 m"), std::string::npos) << info.out;
  const CliRun push = run("push --table " + table + " --body " + kBox + " --start -1,0,0 --out " +
                          temp("push.csv"));
  ASSERT_EQ(push.code, 0) << push.err;
  EXPECT_NE(push.out.find("\"reached\": true"), std::string::npos) << push.out;
  // The closed-loop studies run with this table (data only; the plots are `make figures`'). Without
  // the replanned and informed-plan comparisons, which take minutes (replanningLaw has its own
  // test).
  const CliRun studies = run("reproduce control --no-plots --table-law-only --table " + table +
                             " --out " + temp("ctl"));
  ASSERT_EQ(studies.code, 0) << studies.err;
  for (const char* f : {"fig4_1_4", "fig4_5_7", "fig4_8_11", "fig4_12_15"})
    EXPECT_TRUE(fs::exists(temp("ctl") + "/" + f + ".csv")) << f;
  // Flip one byte in the middle of the file.
  std::string text = slurp(table);
  text[text.size() / 2] = text[text.size() / 2] == '1' ? '2' : '1';
  const std::string bad = writeTemp("bad.table", text);
  expectUserError("table-info " + bad, "checksum");
  expectUserError(
      "push --table " + bad + " --body " + kBox + " --start -1,0,0 --out " + temp("p2.csv"),
      "checksum", temp("p2.csv"));
  const std::string other =
      writeTemp("other.yaml", slurp(kBox).replace(slurp(kBox).find("mass: 2.0"), 9, "mass: 3.0"));
  expectUserError(
      "push --table " + table + " --body " + other + " --start -1,0,0 --out " + temp("p3.csv"),
      "body", temp("p3.csv"));
  expectUserError("push --table " + table + " --body " + kBox +
                      " --start -1,0,0 --support-friction-scale 9:2 --out " + temp("p4.csv"),
                  "support 9", temp("p4.csv"));
  expectUserError("build-table --body " + kBox + " --positions 0 --out " + temp("x.table"),
                  "positions", temp("x.table"));
  expectUserError("push --table " + table + " --body " + kBox +
                      " --start -1,0,0 --open-loop --replan 0.25 --out " + temp("p5.csv"),
                  "exclude", temp("p5.csv"));
  expectUserError("push --table " + table + " --body " + kBox +
                      " --start -1,0,0 --replan 0 --out " + temp("p6.csv"),
                  "replan", temp("p6.csv"));
  expectUserError("push --table " + table + " --body " + kBox +
                      " --start -1,0,0 --replan 0.25 --adaptive 0.25 --out " + temp("p7.csv"),
                  "exclude", temp("p7.csv"));
  expectUserError("push --table " + table + " --body " + kBox +
                      " --start -1,0,0 --adaptive -1 --out " + temp("p8.csv"),
                  "adaptive", temp("p8.csv"));
  expectUserError("push --table " + table + " --body " + kBox +
                      " --start -1,0,0 --adaptive 0.25 --loops maybe --out " + temp("p9.csv"),
                  "yes or no", temp("p9.csv"));
  expectUserError("push --table " + table + " --body " + kBox +
                      " --start -1,0,0 --loops yes --out " + temp("p10.csv"),
                  "only with", temp("p10.csv"));
  // The adaptive law from the command line: undisturbed it is the table law (the same JSON but
  // for its mode).
  const CliRun adaptive = run("push --table " + table + " --body " + kBox +
                              " --start -1,0,0 --adaptive 0.25 --out " + temp("pa.csv"));
  ASSERT_EQ(adaptive.code, 0) << adaptive.err;
  EXPECT_EQ(adaptive.out.substr(0, adaptive.out.find("\"mode\"")),
            push.out.substr(0, push.out.find("\"mode\"")));
  EXPECT_NE(adaptive.out.find("\"mode\": \"adaptive\""), std::string::npos) << adaptive.out;
  expectUserError("reproduce planning --table-law-only --out " + temp("pl"), "table-law-only");
  expectUserError("build-table --body " + kBox + " --grid-x -1,x --out " + temp("y.table"),
                  "grid-x", temp("y.table"));
  expectUserError("build-table --body " + kBox + " --grid-x -1, --out " + temp("y.table"), "grid-x",
                  temp("y.table"));
}

// track: the tracker on a real bag without a master (the empty-room scans: no box, so almost
// every line is `none`; the tracker's own test bounds the rate at 1 %), and its refusals.
TEST(Cli, TrackRunsOnABag) {
  const std::string bag =
      std::string(POINT_PUSH_SOURCE_DIR) + "/../shared/data/bags/empty_rooms_3hokuyo.bag";
  if (!fs::exists(bag)) {
    ADD_FAILURE() << "MISSING TEST DATA: " << bag << " (../shared/data/bags beside the repository)";
    return;
  }
  const std::string out = temp("track.csv");
  const CliRun r =
      run("track --bag " + bag + " --topic /left_scan --region -30,30,-30,30 --out " + out);
  ASSERT_EQ(r.code, 0) << r.err;
  std::ifstream in(out);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "stamp,x,y,theta,status,length,width");
  int rows = 0, found = 0;
  while (std::getline(in, line)) {
    ++rows;
    found += line.find(",tracking") != std::string::npos;
    // The stamp exactly as sec.nsec: 10 significant digits rounded these epoch stamps to whole
    // seconds.
    const std::string stamp = line.substr(0, line.find(','));
    ASSERT_EQ(stamp.size(), 20u) << line;  // 10 digits, '.', 9 digits
    EXPECT_EQ(stamp[10], '.') << line;
    if (rows == 1) {
      EXPECT_EQ(stamp, "1394219504.572257250");  // the bag's first /left_scan
    }
  }
  EXPECT_EQ(rows, 435);
  EXPECT_LE(found, 435 / 100);
  expectUserError("track --bag /nonexistent.bag --topic /scan --out " + temp("t2.csv"),
                  "cannot be read", temp("t2.csv"));
  expectUserError("track --bag " + bag + " --topic /nope --out " + temp("t3.csv"),
                  "no messages on topic", temp("t3.csv"));
  expectUserError(
      "track --bag " + bag + " --topic /left_scan --footprint 0,0.3 --out " + temp("t4.csv"),
      "tracker parameters", temp("t4.csv"));
  expectUserError(
      "track --bag " + bag + " --topic /left_scan --corner-radius 0.2 --out " + temp("t5.csv"),
      "corner_radius", temp("t5.csv"));
  expectUserError(
      "track --bag " + bag + " --topic /left_scan --size-tolerance 0.01 --out " + temp("t6.csv"),
      "size-tolerance", temp("t6.csv"));
  expectUserError(
      "track --bag " + bag + " --topic /left_scan --mount base:0.1,0,0 --out " + temp("t7.csv"),
      "--mount: only with --frame or --odom", temp("t7.csv"));
  expectUserError("track --bag " + bag +
                      " --topic /left_scan --odom odom --mount base:0.1,0 --out " + temp("t8.csv"),
                  "--mount: must be P:X,Y,YAW", temp("t8.csv"));
  expectUserError("track --bag " + bag + " --topic /left_scan --odom odom --mount 0.1,0,0 --out " +
                      temp("t9.csv"),
                  "--mount: must be P:X,Y,YAW", temp("t9.csv"));
}

// ---------------------------------------------------------------------------------------------
// Hostile input: one line on stderr and exit code 2, never an abort or a signal.

namespace {

std::string bagWithByte(const std::string& name, size_t at, unsigned char original,
                        unsigned char value) {
  std::string bytes = slurp(std::string(POINT_PUSH_SOURCE_DIR) + "/bags/sim_push.bag");
  if (bytes.size() <= at || static_cast<unsigned char>(bytes[at]) != original) return "";
  bytes[at] = static_cast<char>(value);
  std::ofstream(temp(name), std::ios::binary) << bytes;
  return temp(name);
}

}  // namespace

// A corrupted bag that opens fine fails while its messages are read: rosbag and ros::serialization
// exceptions (here StreamOverrunException: the ranges count of the 114th scan on /scan made
// 46 000 from 682) used to escape and abort (SIGABRT); a truncated bag is refused at open.
TEST(Cli, CorruptedBagsAreRefused) {
  const std::string overrun = bagWithByte("overrun.bag", 686374, 0x02, 0xb3);
  ASSERT_FALSE(overrun.empty())
      << "bags/sim_push.bag changed: find the first scan's ranges count again";
  const std::string out = temp("corrupt.csv");
  expectUserError("track --bag " + overrun + " --topic /scan --out " + out, "corrupted bag", out);
  std::string bytes = slurp(std::string(POINT_PUSH_SOURCE_DIR) + "/bags/sim_push.bag");
  std::ofstream(temp("cut.bag"), std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  expectUserError("track --bag " + temp("cut.bag") + " --topic /scan --out " + out, "cut.bag", out);
  expectUserError("track --bag /dev/zero --topic /scan --out " + out, "not a regular file", out);
  expectUserError("track --bag " + ::testing::TempDir() + " --topic /scan --out " + out,
                  "is a directory", out);
}

// Devices and directories as input files: refused by name before reading (/dev/zero was read until
// bad_alloc aborted; a directory was "empty file").
TEST(Cli, DevicesAndDirectoriesAreRefused) {
  const std::string table = std::string(POINT_PUSH_SOURCE_DIR) + "/config/default.table";
  const std::string dir = ::testing::TempDir();
  const std::string out = temp("dev.csv");
  expectUserError("table-info /dev/zero", "not a regular file");
  expectUserError("table-info " + dir, "is a directory");
  expectUserError("steady --body /dev/zero --speed 0.1 --angle 0.3", "not a regular file");
  expectUserError("steady --body " + dir + " --speed 0.1 --angle 0.3", "is a directory");
  expectUserError("push --table /dev/zero --body " + kBox + " --start -1,0,0 --out " + out,
                  "not a regular file", out);
  expectUserError("push --table " + table + " --body /dev/zero --start -1,0,0 --out " + out,
                  "not a regular file", out);
  expectUserError("simulate --body " + kBox + " --pusher-path /dev/zero --out " + out,
                  "not a regular file", out);
  expectUserError("simulate --body " + kBox + " --pusher-path " + dir + " --out " + out,
                  "is a directory", out);
}

// A table whose checksum is valid but whose speed or theta_scale is 1e300: refused at load naming
// the field (push stopped with SIGFPE), as are speed -1 and phi beyond max_angle.
TEST(Cli, TableContentIsCheckedBehindTheChecksum) {
  const std::string text = slurp(std::string(POINT_PUSH_SOURCE_DIR) + "/config/default.table");
  const std::string out = temp("content.csv");
  const struct {
    std::string file, field;
  } cases[] = {
      {writeTemp("speed.table", table_file_edit::withField(text, "speed", "1e300")), "speed"},
      {writeTemp("negspeed.table", table_file_edit::withField(text, "speed", "-1")), "speed"},
      {writeTemp("scale.table", table_file_edit::withField(text, "theta_scale", "1e300")),
       "theta_scale"},
      {writeTemp("angle.table", table_file_edit::withField(text, "max_angle", "10")), "max_angle"},
      {writeTemp("segments.table", table_file_edit::withField(text, "segments", "0")), "segments"},
      {writeTemp("phi.table", table_file_edit::withSample(text, 3, "-1 -0.45 0 100")), "phi"},
  };
  for (const auto& c : cases) {
    expectUserError("table-info " + c.file, c.field);
    expectUserError("push --table " + c.file + " --body " + kBox + " --start -1,0,0 --out " + out,
                    c.field, out);
  }
}

// Absurd numbers on the command line are refused with the option named: a start at 1e300 m and a
// speed of 1e300 m/s stopped `push` with SIGFPE (in the table's geometry), a control period of
// 1e-300 s "reached" the goal in 2e-297 s, --duration 1e300 and --dt 1e-300 wrote an empty CSV
// with exit 0, and --range -1e300,1e300 on the flat fence never ended.
TEST(Cli, AbsurdNumbersAreRefused) {
  const std::string table = std::string(POINT_PUSH_SOURCE_DIR) + "/config/default.table";
  const std::string out = temp("absurd.csv");
  const std::string push = "push --table " + table + " --body " + kBox + " --out " + out + " ";
  expectUserError(push + "--start 1e300,0,0", "--start", out);
  expectUserError(push + "--start 0,0,1e300", "--start", out);
  expectUserError(push + "--start -1,0,0 --goal 0,-1e300,0", "--goal", out);
  expectUserError(push + "--start -1,0,0 --speed 1e300", "--speed", out);
  expectUserError(push + "--start -1,0,0 --control-period 1e-300", "--control-period", out);
  expectUserError(push + "--start -1,0,0 --control-period 0.0123", "--control-period", out);
  expectUserError(push + "--start -1,0,0 --max-time 1e300", "--max-time", out);
  expectUserError(push + "--start -1,0,0 --support-friction-scale 0:1e300",
                  "--support-friction-scale", out);
  const std::string sim = "simulate --body " + kBox + " --speed 0.1 --angle 0.2 --out " + out + " ";
  expectUserError(sim + "--duration 1e300", "--duration", out);
  expectUserError(sim + "--duration 1 --dt 1e-300", "--dt", out);
  expectUserError(sim + "--duration 1 --start 1e300,0,0", "--start", out);
  expectUserError(
      "simulate --body " + kBox + " --speed 1e300 --angle 0.2 --duration 1 --out " + out, "--speed",
      out);
  expectUserError("steady --body " + kBox + " --speed 1e300 --angle 0.2", "--speed");
  const auto start = std::chrono::steady_clock::now();
  expectUserError(
      "fence --flat-fence --object-radius 0.2 --fc-radius 0.1 --fc-angle 3 --range -1e300,1e300",
      "--range");
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 10.0);
  // The limits themselves are fine: a whole-step control period, a speed at the table's bound.
  const CliRun ok = run(push + "--start -1,0,0 --control-period 0.1 --max-time 5");
  EXPECT_EQ(ok.code, 0) << ok.err;
}

// Body files with absurd values, duplicate keys or a second document: exit 2 naming the field (mass
// 1e308 and footprint 1e200 silently gave omega = 0; mu 1e300 aborted `steady` with "step size
// underflow"; duplicates and a second document were silently ignored).
TEST(Cli, BadBodyFilesAreRefused) {
  const std::string box = slurp(kBox);
  const auto edited = [&](const std::string& name, const std::string& from, const std::string& to) {
    std::string text = box;
    const size_t at = text.find(from);
    if (at == std::string::npos) throw std::runtime_error("config/box.yaml has no '" + from + "'");
    return writeTemp(name, text.replace(at, from.size(), to));
  };
  const std::string steady = " --speed 0.1 --angle 0.3";
  expectUserError(
      "steady --body " +
          edited("mu.yaml", "{x: 0.15, y: 0.15, mu: 0.3}", "{x: 0.15, y: 0.15, mu: 1e300}") +
          steady,
      "supports[0].mu");
  expectUserError("steady --body " + edited("mass.yaml", "mass: 2.0", "mass: 1e308") + steady,
                  "mass");
  expectUserError("steady --body " +
                      edited("fp.yaml", "footprint: [0.3, 0.3]", "footprint: [1e200, 1e200]") +
                      steady,
                  "footprint");
  expectUserError("steady --body " + writeTemp("dup.yaml", box + "mass: 5.0\n") + steady,
                  "duplicate key");
  expectUserError("steady --body " + writeTemp("docs.yaml", box + "---\nmass: 5.0\n") + steady,
                  "YAML documents");
}

// `point_push --help` names all four studies of `reproduce`.
TEST(Cli, HelpListsEveryReproduceStudy) {
  const CliRun r = run("--help");
  ASSERT_EQ(r.code, 0);
  const std::string line = r.out.substr(r.out.find("reproduce"), 120);
  for (const char* study : {"case-study-1", "curved-fence", "planning", "control"})
    EXPECT_NE(line.find(study), std::string::npos) << study << " in: " << line;
}

// world-push: one push in the MuJoCo world with the laser tracker; the JSON's error is the
// world's ground truth. The table law from the thesis's symmetric start delivers within the
// system tests' 5 cm / 0.1 rad (whole_loop_test pins the laws down; this checks the command).
TEST(Cli, WorldPushPrintsTheOutcome) {
  const std::string root = POINT_PUSH_SOURCE_DIR;
  const std::string world = root + "/config/world.yaml", table = root + "/config/default.table";
  const std::string base = "world-push --body " + kBox + " --table " + table + " --world " + world;
  const CliRun r = run(base + " --start -0.9,0.3,0 --law table");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("\"reached\": true"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("\"phase\": \"done\""), std::string::npos) << r.out;
  expectUserError(base + " --start -0.9,0.3,0 --law magic", "--law: must be table, replan or");
  expectUserError(base, "--start");
  expectUserError(base + " --start -0.9,0.3,nan", "--start");
  expectUserError(base + " --start -0.9,0.3,0 --support-friction-scale 9:2", "support 9");
}

// campaign: the episodes are drawn from the seed (the same seed, the same lines, byte for byte)
// and the summary counts what the episode lines say. Two short episodes (20 s of simulated time
// each): the runner, not the rate (issue 16's campaign figures are in doc/control.md).
TEST(Cli, CampaignIsReproducibleAndItsSummaryAddsUp) {
  const std::string root = POINT_PUSH_SOURCE_DIR;
  const std::string base = "campaign --body " + kBox + " --table " + root +
                           "/config/default.table --world " + root +
                           "/config/world.yaml --episodes 2 --seed 3 --time-limit 20";
  const CliRun a = run(base), b = run(base);
  ASSERT_EQ(a.code, 0) << a.err;
  EXPECT_EQ(a.out, b.out);
  std::vector<std::string> lines;
  std::istringstream in(a.out);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  ASSERT_EQ(lines.size(), 3u) << a.out;
  int delivered = 0;
  for (int i = 0; i < 2; ++i) {
    EXPECT_NE(lines[i].find("\"episode\": " + std::to_string(i)), std::string::npos) << lines[i];
    delivered += lines[i].find("\"delivered\": true") != std::string::npos;
  }
  EXPECT_NE(lines[2].find("\"episodes\": 2, \"delivered\": " + std::to_string(delivered)),
            std::string::npos)
      << lines[2];
  EXPECT_NE(a.err.find("campaign: episode 2/2"), std::string::npos) << a.err;  // progress
  // --only reruns an episode alone: the same line as in the whole campaign (it draws from the
  // seed and its index only), and a summary of that one episode.
  const CliRun only = run(base + " --only 1");
  ASSERT_EQ(only.code, 0) << only.err;
  EXPECT_EQ(only.out.substr(0, only.out.find('\n')), lines[1]);
  EXPECT_NE(only.out.find("\"episodes\": 1, "), std::string::npos) << only.out;
  expectUserError(base + " --only 2", "--only");
  expectUserError(base + " --only 0,0", "--only");
  expectUserError(base + " --episodes 0", "--episodes");
  expectUserError(base + " --law magic", "--law");
}
