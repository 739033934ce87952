// gtest (no .test: it starts its own master): the package as `catkin_make install` leaves it in
// a prefix works on its own. Every command runs in a shell whose environment is only the
// prefix's setup.bash (env -i: nothing from the build, its devel space or this test's
// ROS_PACKAGE_PATH), so each $(find point_push), node, message and file resolves in the prefix
// or not at all. `make test` installs into POINT_PUSH_INSTALL_PREFIX (the workspace's install/,
// emptied first) before it runs the tests; run alone, this test needs that install first.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

namespace {

namespace fs = std::filesystem;

const std::string kSource = POINT_PUSH_SOURCE_DIR;
const std::string kPrefix = POINT_PUSH_INSTALL_PREFIX;
const std::string kShare = kPrefix + "/share/point_push";

struct Outcome {
  int status = -1;  ///< exit status; 124 when timeout fired; -1 when it did not exit normally
  std::string output;
};

std::string readFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A scratch directory of this process's, removed at the end.
class Scratch {
 public:
  Scratch()
      : path_(fs::temp_directory_path() / ("point_push_install_test_" + std::to_string(getpid()))) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

/// `commands` (bash) in the installed prefix's environment only, stdout and stderr together,
/// killed after `timeout` [s]. The script goes through a file: no quoting to get wrong.
Outcome inPrefix(const Scratch& scratch, const std::string& commands, double timeout) {
  static int count = 0;
  const fs::path script = scratch.path() / ("commands_" + std::to_string(++count) + ".bash");
  std::ofstream(script) << "set -e\nsource '" << kPrefix << "/setup.bash'\n" << commands << '\n';
  const char* ros_home = std::getenv("ROS_HOME");  // make test keeps the logs in the build dir
  const std::string home = ros_home != nullptr ? ros_home : (scratch.path() / "ros").string();
  const std::string command = "timeout -k 10 " + std::to_string(timeout) +
                              " env -i PATH=/usr/bin:/bin HOME='" + scratch.path().string() +
                              "' ROS_HOME='" + home + "' bash '" + script.string() + "' 2>&1";
  Outcome r;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return r;
  std::array<char, 4096> buffer{};
  while (fgets(buffer.data(), buffer.size(), pipe) != nullptr) r.output += buffer.data();
  const int raw = pclose(pipe);
  if (raw != -1 && WIFEXITED(raw)) r.status = WEXITSTATUS(raw);
  return r;
}

class Installed : public ::testing::Test {
 protected:
  void SetUp() override {
    ASSERT_TRUE(fs::exists(kPrefix + "/setup.bash"))
        << "no installed prefix at " << kPrefix << " (make test runs catkin_make install first)";
  }
  Scratch scratch_;
};

// The prefix is the only point_push the environment knows.
TEST_F(Installed, FindsThePackageInThePrefix) {
  const Outcome r = inPrefix(scratch_, "rospack find point_push", 30.0);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output, kShare + "\n");
}

// Every launch file, configuration file (the default table among them), script and bag of the
// repository is in the share directory, identical: a directory or file left out of the install
// rules, or a stale one, fails here by name.
TEST_F(Installed, ShareHoldsTheLaunchFilesConfigScriptsAndBags) {
  int files = 0;
  for (const char* dir : {"launch", "config", "scripts", "bags"}) {
    for (const auto& entry : fs::directory_iterator(kSource + "/" + dir)) {
      if (!entry.is_regular_file()) continue;
      const fs::path installed = fs::path(kShare) / dir / entry.path().filename();
      ++files;
      ASSERT_TRUE(fs::is_regular_file(installed)) << installed << " not installed";
      EXPECT_EQ(fs::file_size(installed), fs::file_size(entry.path())) << installed;
      if (fs::file_size(entry.path()) < (1u << 20)) {  // (the bags: their sizes)
        EXPECT_TRUE(readFile(installed) == readFile(entry.path()))
            << installed << " differs from the source";
      }
    }
  }
  EXPECT_TRUE(fs::is_regular_file(kShare + "/config/default.table"));
  EXPECT_GT(files, 20);
  // Nothing in the prefix is a link out of it (the workspace's package entries are links into
  // the checkout: a rule that copies one as a link ties the prefix to the checkout).
  for (const auto& entry : fs::recursive_directory_iterator(kPrefix)) {
    if (!entry.is_symlink()) continue;
    const std::string target = fs::weakly_canonical(entry.path()).string();
    EXPECT_EQ(target.rfind(kPrefix + "/", 0), 0u)
        << entry.path() << " links out of the prefix, to " << target;
  }
  EXPECT_FALSE(fs::is_symlink(kShare + "/package.xml"));
  EXPECT_TRUE(fs::is_regular_file(kShare + "/package.xml"));
  // The launch-prefix wrapper and the plot scripts are run, not read.
  EXPECT_EQ(access((kShare + "/scripts/end_roslaunch_after.sh").c_str(), X_OK), 0);
}

// Every installed launch file loads as roslaunch loads it (its $(find point_push) includes and
// rosparam files, evaluated in the prefix), each point_push node it starts is an executable of
// the prefix, and each parameter naming a file of the share directory (the default table, the
// body, the world) names one that is there. The launch files sim.launch's push below does not
// start (robot.launch, replay.launch, the recording ones) are checked here.
TEST_F(Installed, EveryLaunchFileResolvesInThePrefix) {
  const fs::path check = scratch_.path() / "load_launch_files.py";
  std::ofstream(check) << R"py(import os, sys
import roslaunch.config, roslib.packages, rospkg
share = rospkg.RosPack().get_path('point_push')
prefix = os.path.dirname(os.path.dirname(share))
launch = os.path.join(share, 'launch')
for f in sorted(os.listdir(launch)):
    try:
        c = roslaunch.config.load_config_default([os.path.join(launch, f)], None, verbose=False)
    except Exception as e:
        sys.exit('%s: %s' % (f, e))
    for n in c.nodes:
        if n.package == 'point_push':
            exe = roslib.packages.find_node(n.package, n.type)
            if not exe or not exe[0].startswith(prefix + '/'):
                sys.exit('%s: node %s: %s is not an executable of the prefix (%s)'
                         % (f, n.name, n.type, exe))
    for name, p in c.params.items():
        value = p.value
        if isinstance(value, str) and value.startswith(share + '/') and not os.path.exists(value):
            sys.exit('%s: %s = %s does not exist' % (f, name, value))
    print('loaded', f)
)py";
  const Outcome r = inPrefix(scratch_, "python3 '" + check.string() + "'", 60.0);
  ASSERT_EQ(r.status, 0) << r.output;
  for (const auto& entry : fs::directory_iterator(kSource + "/launch"))
    EXPECT_NE(r.output.find("loaded " + entry.path().filename().string() + "\n"), std::string::npos)
        << entry.path() << ":\n"
        << r.output;
}

// Every node (one per src/nodes/<name>_node.cpp) and the CLI are executables of the prefix, each
// libpoint_push_*.so they need resolves to the prefix's lib/ (a library left out of the install,
// or one found elsewhere, fails), and rosrun finds the CLI and runs it.
TEST_F(Installed, NodesAndCliRunOnThePrefixsLibraries) {
  std::string executables = "point_push";
  for (const auto& entry : fs::directory_iterator(kSource + "/src/nodes"))
    if (entry.path().extension() == ".cpp") executables += " " + entry.path().stem().string();
  const Outcome r =
      inPrefix(scratch_,
               "for n in " + executables +
                   "; do\n"
                   "  f='" +
                   kPrefix +
                   "/lib/point_push/'$n\n"
                   "  [ -x \"$f\" ] || { echo \"$f: not installed\"; exit 1; }\n"
                   "  if ldd \"$f\" | grep -E 'libpoint_push_[a-z]+\\.so' | grep -v '=> " +
                   kPrefix +
                   "/lib/'; then echo \"$f: a library not from the prefix\"; exit 1; fi\n"
                   "done\n"
                   "rosrun point_push point_push --help | head -3",
               30.0);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_GT(executables.size(), std::string("point_push sim_node").size());
  EXPECT_NE(r.output.find("usage: point_push"), std::string::npos) << r.output;
}

// The CLI's plot scripts travel with its prefix: a copy of the installed tool in a prefix of its
// own runs that prefix's share/point_push/scripts (here a stand-in plot_case_study.py that only
// leaves a mark), not the source tree's it was built beside. `reproduce case-study-1` is the
// quickest study (about a second).
TEST_F(Installed, CliRunsThePlotScriptsOfItsOwnPrefix) {
  const fs::path moved = scratch_.path() / "moved";
  const fs::path tool = moved / "lib/point_push/point_push";
  fs::create_directories(tool.parent_path());
  fs::create_directories(moved / "share/point_push/scripts");
  fs::copy_file(kPrefix + "/lib/point_push/point_push", tool);
  std::ofstream(moved / "share/point_push/scripts/plot_case_study.py")
      << "import pathlib, sys\npathlib.Path(sys.argv[1], 'plotted_by_its_prefix').touch()\n";
  const fs::path out = scratch_.path() / "case-study-1";
  const Outcome r =
      inPrefix(scratch_,
               "'" + tool.string() + "' reproduce case-study-1 --out '" + out.string() + "'", 60.0);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(out / "plotted_by_its_prefix")) << r.output;
}

// The generated message and service code: C++ headers, the Python modules (rostopic and rosservice
// use them) and the definitions rosmsg reads.
TEST_F(Installed, MessagesAndServices) {
  for (const char* h : {"BoxState", "PushStatus", "PlanPush", "PushTo", "LoadTable"})
    EXPECT_TRUE(fs::is_regular_file(kPrefix + "/include/point_push/" + h + ".h")) << h;
  const Outcome r =
      inPrefix(scratch_,
               "python3 -c 'import point_push.msg as m, point_push.srv as s; "
               "print(m.BoxState._type, m.PushStatus._type, s.PlanPush._type, s.PushTo._type, "
               "s.LoadTable._type)'\n"
               "rosmsg show point_push/PushStatus | head -1\n"
               "rossrv show point_push/PlanPush | head -1",
               30.0);
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find(
                "point_push/BoxState point_push/PushStatus point_push/PlanPush point_push/PushTo "
                "point_push/LoadTable"),
            std::string::npos)
      << r.output;
}

// The README's demo from the prefix: sim.launch headless (no rviz, no display) pushes the box to
// the goal and push_goal writes the outcome. Every node, launch include, configuration file and
// the default table come from the prefix. About 25 s of wall time at 1.5x real time (make demo's
// rate); the bound is generous so that a hung launch fails instead of hanging the build.
TEST_F(Installed, SimLaunchPushesTheBoxHeadless) {
  const std::string port = std::to_string(40000 + getpid() % 20000);
  const fs::path out = scratch_.path() / "demo";
  fs::create_directories(out);
  const Outcome r = inPrefix(scratch_,
                             "export ROS_MASTER_URI=http://localhost:" + port +
                                 "\n"
                                 "roslaunch -p " +
                                 port +
                                 " point_push sim.launch exit_when_done:=true rate_factor:=1.5 "
                                 "out_dir:='" +
                                 out.string() + "'",
                             120.0);
  const std::string outcome = readFile(out / "outcome.json");
  ASSERT_FALSE(outcome.empty()) << "no outcome.json (exit status " << r.status << "):\n"
                                << r.output;
  EXPECT_NE(outcome.find("\"reached\": true"), std::string::npos) << outcome << r.output;
  EXPECT_EQ(r.output.find("[ERROR]"), std::string::npos) << r.output;
}

}  // namespace
