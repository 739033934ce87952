// rostest (test/ros/parameters.test): the planner's and the box tracker's start-up checks against
// a real master. PlannerNodeParams / BoxTrackerNodeParams::validate() (ranges), readParameters()
// (types, unknown names) on parameters this test sets, and the real planner_node and
// box_tracker_node, sim_node and controller_node executables exiting 1 with a ROS_FATAL that
// names the parameter (or the file and its problem).
#include "point_push/ros/parameters.h"

#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sys/wait.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <iterator>
#include <string>
#include <vector>

#include "point_push/ros/box_tracker_node.h"
#include "point_push/ros/planner_node.h"

namespace {

using point_push::BoxTrackerNodeParams;
using point_push::BoxTrackerParams;
using point_push::PlannerNodeParams;
using point_push::readParameters;

const std::string kBoxFile = std::string(POINT_PUSH_SOURCE_DIR) + "/config/box.yaml";

/// "" stays "", an error is reduced to the parameter name it starts with ("<name>: ..." from the
/// nodes, "<name> = <value>: ..." from the tracker core's BoxTrackerParams::validate()).
std::string named(const std::string& error) { return error.substr(0, error.find_first_of(": ")); }

PlannerNodeParams validParams() {
  PlannerNodeParams p;
  p.body_file = kBoxFile;
  return p;
}

TEST(PlannerNodeParams, DefaultsWithABodyFileAreValid) {
  EXPECT_EQ(validParams().validate(), "");
  EXPECT_EQ(named(PlannerNodeParams().validate()), "body_file");  // required, no default
}

TEST(PlannerNodeParams, EachBadValueIsNamed) {
  PlannerNodeParams p = validParams();
  for (double speed : {0.0, -0.1, std::nan("")}) {
    p.defaults.speed = speed;
    EXPECT_EQ(named(p.validate()), "speed") << speed;
  }
  p = validParams();
  p.defaults.segments = 0;
  EXPECT_EQ(named(p.validate()), "segments");
  p = validParams();
  for (double max_angle : {0.0, -0.2, 1.5708, 2.0, std::nan("")}) {
    p.defaults.max_angle = max_angle;
    EXPECT_EQ(named(p.validate()), "max_angle") << max_angle;
  }
  p = validParams();
  for (const char* frame : {"", "/odom"}) {
    p.frame_id = frame;
    EXPECT_EQ(named(p.validate()), "frame_id") << frame;
  }
  p = validParams();
  for (double speed : {0.001, 1e300}) {  // outside what the planner accepts in a request
    p.defaults.speed = speed;
    EXPECT_EQ(named(p.validate()), "speed") << speed;
  }
  p = validParams();
  for (double deadline : {0.0, -1.0, 601.0, std::nan(""), HUGE_VAL}) {
    p.deadline = deadline;
    EXPECT_EQ(named(p.validate()), "deadline") << deadline;
  }
  p = validParams();
  for (int threads : {0, -1, 65}) {
    p.threads = threads;
    EXPECT_EQ(named(p.validate()), "threads") << threads;
  }
}

/// Parameters of a fresh private namespace on the master (one per case, so cases do not mix).
class ReadParameters : public ::testing::Test {
 protected:
  ros::NodeHandle caseNamespace() {
    return ros::NodeHandle(
        "/read_parameters_" +
        std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
  }
};

TEST_F(ReadParameters, ReadsEveryParameter) {
  ros::NodeHandle nh = caseNamespace();
  nh.setParam("body_file", kBoxFile);
  nh.setParam("speed", 1);  // an integer where a double is expected is accepted
  nh.setParam("segments", 4);
  nh.setParam("max_angle", 0.3);
  nh.setParam("frame_id", "map");
  nh.setParam("deadline", 2);  // an integer again
  nh.setParam("threads", 3);
  PlannerNodeParams p;
  EXPECT_EQ(readParameters(nh, &p), "");
  EXPECT_EQ(p.deadline, 2.0);
  EXPECT_EQ(p.threads, 3);
  EXPECT_EQ(p.body_file, kBoxFile);
  EXPECT_EQ(p.defaults.speed, 1.0);
  EXPECT_EQ(p.defaults.segments, 4);
  EXPECT_EQ(p.defaults.max_angle, 0.3);
  EXPECT_EQ(p.frame_id, "map");
}

// A node's parameters are one table (issue 14): every name in it is known and read into its field,
// in table order (the first wrong one is the message); a name not in it is refused, listing the
// table's names.
TEST_F(ReadParameters, OneFieldTableDrivesTheCheckAndTheReaders) {
  ros::NodeHandle nh = caseNamespace();
  nh.setParam("rate", 2);
  nh.setParam("name", "x");
  nh.setParam("point", std::vector<double>{1.0, 2.0});
  double rate = 0.0;
  int count = 7;  // not set: left alone
  bool on = false;
  std::string name;
  std::vector<double> point;
  const point_push::ParameterFields fields{
      point_push::field("rate", &rate), point_push::field("count", &count),
      point_push::field("on", &on), point_push::field("name", &name),
      point_push::field("point", &point, 2)};
  const XmlRpc::XmlRpcValue all = point_push::privateParameters(nh);
  EXPECT_EQ(point_push::readFields(all, fields), "");
  EXPECT_EQ(rate, 2.0);
  EXPECT_EQ(count, 7);
  EXPECT_EQ(name, "x");
  EXPECT_EQ(point, (std::vector<double>{1.0, 2.0}));
  nh.setParam("on", 1);
  nh.setParam("count", 1.5);
  EXPECT_EQ(point_push::readFields(point_push::privateParameters(nh), fields),
            "count: must be an integer");
  nh.setParam("count", 3);
  EXPECT_EQ(point_push::readFields(point_push::privateParameters(nh), fields),
            "on: must be true or false");
  nh.setParam("on", true);
  nh.setParam("typo", 1);
  EXPECT_EQ(point_push::readFields(point_push::privateParameters(nh), fields),
            "typo: unknown parameter (known: count, name, on, point, rate)");
}

TEST_F(ReadParameters, UnsetParametersKeepTheirDefaults) {
  ros::NodeHandle nh = caseNamespace();
  nh.setParam("body_file", kBoxFile);
  PlannerNodeParams p;
  EXPECT_EQ(readParameters(nh, &p), "");
  const PlannerNodeParams defaults;
  EXPECT_EQ(p.defaults.speed, defaults.defaults.speed);
  EXPECT_EQ(p.defaults.segments, defaults.defaults.segments);
  EXPECT_EQ(p.defaults.max_angle, defaults.defaults.max_angle);
  EXPECT_EQ(p.frame_id, defaults.frame_id);
}

TEST_F(ReadParameters, NothingSetNamesTheRequiredBodyFile) {
  PlannerNodeParams p;
  EXPECT_EQ(named(readParameters(caseNamespace(), &p)), "body_file");
}

TEST_F(ReadParameters, WrongTypesAreNamedNotConverted) {
  ros::NodeHandle nh = caseNamespace();
  nh.setParam("body_file", kBoxFile);
  nh.setParam("segments", 6.7);  // NodeHandle::getParam(int&) would round this to 7
  PlannerNodeParams p;
  EXPECT_EQ(readParameters(nh, &p), "segments: must be an integer");
  nh.setParam("segments", 6);
  nh.setParam("speed", "fast");
  EXPECT_EQ(readParameters(nh, &p), "speed: must be a number");
  nh.setParam("speed", 0.1);
  nh.setParam("frame_id", 3);
  EXPECT_EQ(readParameters(nh, &p), "frame_id: must be a string");
}

TEST_F(ReadParameters, UnknownNamesAreRefused) {
  ros::NodeHandle nh = caseNamespace();
  nh.setParam("body_file", kBoxFile);
  nh.setParam("sped", 0.2);  // a typo of speed
  PlannerNodeParams p;
  EXPECT_EQ(named(readParameters(nh, &p)), "sped");
}

TEST_F(ReadParameters, OutOfRangeValuesAreNamed) {
  ros::NodeHandle nh = caseNamespace();
  nh.setParam("body_file", kBoxFile);
  nh.setParam("max_angle", 1.6);
  PlannerNodeParams p;
  EXPECT_EQ(named(readParameters(nh, &p)), "max_angle");
}

struct NodeRun {
  int status = -1;  ///< exit status, or -1 when the process did not exit normally
  std::string output;
};

/// Runs a real node executable (under this test's master) with command-line arguments, bounded
/// by `timeout` [s] (coreutils timeout exits 124 when it fires).
NodeRun runNode(const std::string& executable, const std::string& args) {
  double timeout = 30.0;
  ros::NodeHandle("~").getParam("exit_timeout", timeout);
  const std::string command =
      "timeout " + std::to_string(timeout) + " " + executable + " " + args + " 2>&1";
  NodeRun run;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return run;
  std::array<char, 512> buffer{};
  while (fgets(buffer.data(), buffer.size(), pipe) != nullptr) run.output += buffer.data();
  const int raw = pclose(pipe);
  if (raw != -1 && WIFEXITED(raw)) run.status = WEXITSTATUS(raw);
  return run;
}

NodeRun runPlannerNode(const std::string& args) { return runNode(PLANNER_NODE_EXECUTABLE, args); }

/// The box tracker node's executable. The build defines only PLANNER_NODE_EXECUTABLE for the
/// tests; every node is built into the same devel lib directory (src/nodes/<name>_node.cpp ->
/// <name>_node), so the tracker is found beside the planner.
std::string trackerNodeExecutable() {
  const std::string planner = PLANNER_NODE_EXECUTABLE;
  return planner.substr(0, planner.rfind('/') + 1) + "box_tracker_node";
}

TEST(PlannerNodeStartUp, BadParameterExitsOneNamingIt) {
  const NodeRun run =
      runPlannerNode("__name:=bad_speed_planner _body_file:=" + kBoxFile + " _speed:=-1");
  EXPECT_EQ(run.status, 1) << run.output;
  EXPECT_NE(run.output.find("/bad_speed_planner/speed"), std::string::npos) << run.output;
}

TEST(PlannerNodeStartUp, MissingBodyFileExitsOneNamingIt) {
  const NodeRun run = runPlannerNode("__name:=no_body_planner _body_file:=/nonexistent/box.yaml");
  EXPECT_EQ(run.status, 1) << run.output;
  EXPECT_NE(run.output.find("/no_body_planner/body_file"), std::string::npos) << run.output;
}

// --------------------------------------------------------------------------------------
// The box tracker node
// --------------------------------------------------------------------------------------
TEST(BoxTrackerNodeParams, DefaultsAreValidAndEachBadValueIsNamed) {
  EXPECT_EQ(BoxTrackerNodeParams().validate(), "");
  struct Case {
    const char* name;
    std::function<void(BoxTrackerNodeParams&)> spoil;
  };
  const double nan = std::nan("");
  const Case cases[] = {
      // the core's own, through BoxTrackerParams::validate()
      {"length", [](BoxTrackerNodeParams& p) { p.tracker.length = -0.3; }},
      {"width", [nan](BoxTrackerNodeParams& p) { p.tracker.width = nan; }},
      {"min_segment_points", [](BoxTrackerNodeParams& p) { p.tracker.min_segment_points = 1; }},
      {"lost_timeout", [](BoxTrackerNodeParams& p) { p.tracker.lost_timeout = 0.0; }},
      // the node's
      {"fixed_frame", [](BoxTrackerNodeParams& p) { p.fixed_frame = ""; }},
      {"fixed_frame", [](BoxTrackerNodeParams& p) { p.fixed_frame = "/odom"; }},
      {"transform_timeout", [](BoxTrackerNodeParams& p) { p.transform_timeout = -0.01; }},
      {"transform_timeout", [nan](BoxTrackerNodeParams& p) { p.transform_timeout = nan; }},
      {"frame_velocity_interval", [](BoxTrackerNodeParams& p) { p.frame_velocity_interval = 0.0; }},
      {"marker_lifetime", [](BoxTrackerNodeParams& p) { p.marker_lifetime = -1.0; }},
  };
  for (const Case& c : cases) {
    BoxTrackerNodeParams p;
    c.spoil(p);
    EXPECT_EQ(named(p.validate()), c.name) << p.validate();
  }
}

TEST_F(ReadParameters, TrackerReadsEveryParameter) {
  // Every numeric parameter set to its default + 10 % (all still valid), read back exactly.
  const std::vector<std::pair<const char*, double BoxTrackerParams::*>> core = {
      {"length", &BoxTrackerParams::length},
      {"width", &BoxTrackerParams::width},
      {"length_tolerance", &BoxTrackerParams::length_tolerance},
      {"width_tolerance", &BoxTrackerParams::width_tolerance},
      {"corner_radius", &BoxTrackerParams::corner_radius},
      {"min_return_fraction", &BoxTrackerParams::min_return_fraction},
      {"side_tolerance", &BoxTrackerParams::side_tolerance},
      {"corner_angle_tolerance", &BoxTrackerParams::corner_angle_tolerance},
      {"outline_tolerance", &BoxTrackerParams::outline_tolerance},
      {"max_fit_rms", &BoxTrackerParams::max_fit_rms},
      {"breakpoint_lambda", &BoxTrackerParams::breakpoint_lambda},
      {"range_sigma", &BoxTrackerParams::range_sigma},
      {"split_distance", &BoxTrackerParams::split_distance},
      {"search_x_min", &BoxTrackerParams::search_x_min},
      {"search_x_max", &BoxTrackerParams::search_x_max},
      {"search_y_min", &BoxTrackerParams::search_y_min},
      {"search_y_max", &BoxTrackerParams::search_y_max},
      {"gate_distance", &BoxTrackerParams::gate_distance},
      {"gate_angle", &BoxTrackerParams::gate_angle},
      {"lost_timeout", &BoxTrackerParams::lost_timeout},
      {"accel_sigma", &BoxTrackerParams::accel_sigma},
      {"angular_accel_sigma", &BoxTrackerParams::angular_accel_sigma},
      {"measurement_sigma_xy", &BoxTrackerParams::measurement_sigma_xy},
      {"measurement_sigma_theta", &BoxTrackerParams::measurement_sigma_theta},
      {"heading_huber", &BoxTrackerParams::heading_huber},
      {"initial_speed_sigma", &BoxTrackerParams::initial_speed_sigma},
      {"initial_angular_speed_sigma", &BoxTrackerParams::initial_angular_speed_sigma}};
  const std::vector<std::pair<const char*, double BoxTrackerNodeParams::*>> node = {
      {"transform_timeout", &BoxTrackerNodeParams::transform_timeout},
      {"frame_velocity_interval", &BoxTrackerNodeParams::frame_velocity_interval},
      {"marker_lifetime", &BoxTrackerNodeParams::marker_lifetime}};
  const BoxTrackerNodeParams d;
  ros::NodeHandle nh = caseNamespace();
  for (const auto& [name, field] : core) nh.setParam(name, 1.1 * (d.tracker.*field));
  for (const auto& [name, field] : node) nh.setParam(name, 1.1 * (d.*field));
  nh.setParam("min_segment_points", d.tracker.min_segment_points + 1);
  nh.setParam("confirm_detections", d.tracker.confirm_detections + 1);
  nh.setParam("fixed_frame", "map");

  BoxTrackerNodeParams p;
  ASSERT_EQ(readParameters(nh, &p), "");
  for (const auto& [name, field] : core)
    EXPECT_EQ(p.tracker.*field, 1.1 * (d.tracker.*field)) << name;
  for (const auto& [name, field] : node) EXPECT_EQ(p.*field, 1.1 * (d.*field)) << name;
  EXPECT_EQ(p.tracker.min_segment_points, d.tracker.min_segment_points + 1);
  EXPECT_EQ(p.tracker.confirm_detections, d.tracker.confirm_detections + 1);
  EXPECT_EQ(p.fixed_frame, "map");
}

TEST_F(ReadParameters, TrackerWrongTypesAndUnknownNamesAreNamed) {
  ros::NodeHandle nh = caseNamespace();
  BoxTrackerNodeParams p;
  nh.setParam("confirm_detections", 2.5);  // not rounded to 2 or 3
  EXPECT_EQ(readParameters(nh, &p), "confirm_detections: must be an integer");
  nh.setParam("confirm_detections", 3);
  nh.setParam("length", "big");
  EXPECT_EQ(readParameters(nh, &p), "length: must be a number");
  nh.setParam("length", 0.3);
  nh.setParam("fixed_frame", 3);
  EXPECT_EQ(readParameters(nh, &p), "fixed_frame: must be a string");
  nh.setParam("fixed_frame", "odom");
  EXPECT_EQ(readParameters(nh, &p), "");
  nh.setParam("lenght", 0.4);  // a typo of length: silently ignored, the box would be 0.3 m
  EXPECT_EQ(named(readParameters(nh, &p)), "lenght");
}

TEST(BoxTrackerNodeStartUp, BadParameterExitsOneNamingIt) {
  const NodeRun run = runNode(trackerNodeExecutable(), "__name:=bad_length_tracker _length:=-0.3");
  EXPECT_EQ(run.status, 1) << run.output;
  EXPECT_NE(run.output.find("/bad_length_tracker/length"), std::string::npos) << run.output;
}

TEST(BoxTrackerNodeStartUp, UnknownParameterExitsOneNamingIt) {
  const NodeRun run = runNode(trackerNodeExecutable(), "__name:=typo_tracker _lenght:=0.3");
  EXPECT_EQ(run.status, 1) << run.output;
  EXPECT_NE(run.output.find("/typo_tracker/lenght"), std::string::npos) << run.output;
}

// --------------------------------------------------------------------------------------
// The sim node and the controller node: their start-up refusals (the parameter, or the file and
// its field, named; exit status 1; nothing advertised, so no robot moves)
// --------------------------------------------------------------------------------------

std::string nodeExecutable(const std::string& name) {  // beside the planner, as above
  const std::string planner = PLANNER_NODE_EXECUTABLE;
  return planner.substr(0, planner.rfind('/') + 1) + name;
}

std::string writeFile(const std::string& name, const std::string& text) {
  const std::string path = "/tmp/point_push_parameters_test_" + name;
  std::ofstream(path) << text;
  return path;
}

const std::string kWorldFile = std::string(POINT_PUSH_SOURCE_DIR) + "/config/world.yaml";
const std::string kTableFile = std::string(POINT_PUSH_SOURCE_DIR) + "/config/default.table";

TEST(SimNodeStartUp, BadParameterOrWorldFileExitsOneNamingIt) {
  NodeRun run =
      runNode(nodeExecutable("sim_node"), "__name:=bad_rate_sim _body_file:=" + kBoxFile +
                                              " _world_file:=" + kWorldFile + " _rate_factor:=-1");
  EXPECT_EQ(run.status, 1) << run.output;
  EXPECT_NE(run.output.find("/bad_rate_sim/rate_factor"), std::string::npos) << run.output;
  const std::string world = writeFile("world.yaml", "robot: {radius: -1}\n");
  run = runNode(nodeExecutable("sim_node"),
                "__name:=bad_world_sim _body_file:=" + kBoxFile + " _world_file:=" + world);
  EXPECT_EQ(run.status, 1) << run.output;
  EXPECT_NE(run.output.find("/bad_world_sim/world_file"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("robot.radius"), std::string::npos) << run.output;
}

TEST(ControllerNodeStartUp, BadParameterOrTableExitsOneNamingIt) {
  const std::string base = " _body_file:=" + kBoxFile;
  NodeRun run = runNode(nodeExecutable("controller_node"), "__name:=bad_timeout_controller" + base +
                                                               " _table_file:=" + kTableFile +
                                                               " _box_timeout:=-1");
  EXPECT_EQ(run.status, 1) << run.output;
  EXPECT_NE(run.output.find("box_timeout"), std::string::npos) << run.output;
  // One digit changed in the middle of the table: the checksum refuses it.
  std::ifstream in(kTableFile);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const size_t i = text.find_first_of("123456789", text.size() / 2);
  text[i] = text[i] == '1' ? '2' : '1';
  run = runNode(
      nodeExecutable("controller_node"),
      "__name:=bad_table_controller" + base + " _table_file:=" + writeFile("bad.table", text));
  EXPECT_EQ(run.status, 1) << run.output;
  EXPECT_NE(run.output.find("/bad_table_controller/table_file"), std::string::npos) << run.output;
  EXPECT_NE(run.output.find("checksum"), std::string::npos) << run.output;
  // A table built for another body (the default table with a 3 kg box).
  std::ifstream box_in(kBoxFile);
  std::string box((std::istreambuf_iterator<char>(box_in)), std::istreambuf_iterator<char>());
  box.replace(box.find("mass: 2.0"), 9, "mass: 3.0");
  run = runNode(nodeExecutable("controller_node"),
                "__name:=other_body_controller _body_file:=" + writeFile("heavy.yaml", box) +
                    " _table_file:=" + kTableFile);
  EXPECT_EQ(run.status, 1) << run.output;
  EXPECT_NE(run.output.find("body"), std::string::npos) << run.output;
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "parameters_test");
  ros::NodeHandle keep_node_up;  // the node shuts down when its last NodeHandle goes
  return RUN_ALL_TESTS();
}
