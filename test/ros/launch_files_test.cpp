// gtest (no .test: it needs no master of its own): the launch files that end by themselves end
// cleanly. roslaunch runs as a user would, on its own master port, bounded by coreutils timeout:
// replay.launch plays bags/sim_tracking.bag through the tracker (no rviz by default, the
// whole-scan overlay for that bag) and exits when the bag ends — through
// scripts/end_roslaunch_after.sh, the launch-prefix that ends a run when its node ends, without
// the red "REQUIRED process has died" banner — and the tracker prints its summary. The wrapper
// passes the exit status on, and sim.launch's exit_when_done puts it on push_goal (the whole
// simulated push is make demo's and the system tests' to run).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <regex>
#include <string>

namespace {

const std::string kSource = POINT_PUSH_SOURCE_DIR;
const std::string kWrapper = kSource + "/scripts/end_roslaunch_after.sh";

struct Outcome {
  int status = -1;  ///< exit status; 124 when timeout fired; -1 when it did not exit normally
  std::string output;
  double seconds = 0.0;  ///< [s] wall time
};

/// `command` through sh, stdout and stderr together, killed after `timeout` [s].
Outcome run(const std::string& command, double timeout) {
  const auto start = std::chrono::steady_clock::now();
  const std::string bounded =
      "timeout -k 10 " + std::to_string(timeout) + " sh -c '" + command + "' 2>&1";
  Outcome r;
  FILE* pipe = popen(bounded.c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buffer{};
  while (fgets(buffer.data(), buffer.size(), pipe) != nullptr) r.output += buffer.data();
  const int raw = pclose(pipe);
  if (raw != -1 && WIFEXITED(raw)) r.status = WEXITSTATUS(raw);
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

/// roslaunch ARGS on a master of its own (a port of this process's, so that parallel builds'
/// tests do not meet).
Outcome roslaunch(const std::string& args, double timeout) {
  const std::string port = std::to_string(20000 + getpid() % 20000);
  return run("ROS_MASTER_URI=http://localhost:" + port + " roslaunch -p " + port + " " + args,
             timeout);
}

/// What roslaunch prints for a required node's end (any exit status), and red text (its errors).
void expectNoErrorBanner(const Outcome& r) {
  EXPECT_EQ(r.output.find("REQUIRED process"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("\x1b[31m"), std::string::npos) << "red output:\n" << r.output;
}

// Not under roslaunch (here: under this test), it only runs the command, and its exit status is
// the command's.
TEST(EndRoslaunchAfter, PassesTheExitStatusOn) {
  EXPECT_EQ(run(kWrapper + " sh -c \"exit 3\"", 10.0).status, 3);
  EXPECT_EQ(run(kWrapper + " true", 10.0).status, 0);
}

TEST(SimLaunch, ExitWhenDoneEndsTheRunThroughTheWrapper) {
  Outcome r = run("roslaunch --args /push_goal point_push sim.launch exit_when_done:=true", 30.0);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("end_roslaunch_after.sh"), std::string::npos) << r.output;
  r = run("roslaunch --args /push_goal point_push sim.launch", 30.0);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output.find("end_roslaunch_after.sh"), std::string::npos) << r.output;
}

// The README's replay command as it is, played at 8x: it ends by itself, no rviz, no error, and
// the tracker's summary shows the whole-scan overlay at work.
TEST(ReplayLaunch, EndsWithTheBagAndTheTrackersSummary) {
  // [s] 105 s of bag at 8x, 2 s delay, start-up and shutdown: about 20 s.
  const Outcome r = roslaunch("point_push replay.launch rate:=8", 90.0);
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output.find("rviz"), std::string::npos) << r.output;
  expectNoErrorBanner(r);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.output, m,
                                std::regex("box_tracker: ([0-9]+) scans, [0-9]+ refused; a pose "
                                           "in odom for ([0-9]+)")))
      << r.output;
  // The bag's 1050 scans (bags/README.md); at 8x on a busy machine the tracker's 10-scan queue
  // may drop one or two (one was lost at 10x).
  EXPECT_LE(std::stoi(m[1]), 1050);
  EXPECT_GE(std::stoi(m[1]), 1040);
  // tracking_replay.test's requirement (at least 95 %: 998 of 1050) with the same overlay; with the
  // default search region about a quarter (264 measured) would get a pose.
  EXPECT_GE(std::stoi(m[2]), 998) << r.output;
}

}  // namespace
