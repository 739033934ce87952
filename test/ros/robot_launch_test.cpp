// rostest (test/ros/robot_launch.test): launch/robot.launch without hardware drivers starts every
// node it names, and each works: the laser's static transform is on tf (published by the
// static_frames node), the tracker answers a scan with box_state, the planner answers plan_push,
// the controller advertises its services and the Turtlebot 2 velocity topic. Before them, the
// static_frames node's parameter checks (StaticFramesParams::validate, readParameters on the
// master, the real executable exiting 1) and its transform maths, without the launch file's nodes.
#include <geometry_msgs/TransformStamped.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <sensor_msgs/LaserScan.h>
#include <std_srvs/Trigger.h>
#include <sys/wait.h>
#include <tf2/LinearMath/Matrix3x3.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <limits>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "point_push/BoxState.h"
#include "point_push/LoadTable.h"
#include "point_push/PlanPush.h"
#include "point_push/PushTo.h"
#include "point_push/ros/static_frames_node.h"

namespace {

using point_push::StaticFrame;
using point_push::StaticFramesParams;

/// "" stays "", an error is reduced to the parameter name it starts with.
std::string named(const std::string& error) { return error.substr(0, error.find(':')); }

StaticFrame laserMount() {
  StaticFrame f;
  f.parent = "base_link";
  f.child = "laser";
  f.x = 0.05, f.z = 0.12, f.yaw = 0.3;
  return f;
}

// --------------------------------------------------------------------------------------
// static_frames: parameters and maths (no launched node needed)
// --------------------------------------------------------------------------------------
TEST(StaticFramesParams, EachBadTransformIsNamed) {
  StaticFramesParams p;
  EXPECT_EQ(named(p.validate()), "transforms");  // none: a node that publishes nothing is a mistake
  p.transforms = {laserMount()};
  EXPECT_EQ(p.validate(), "");
  const auto bad = [](const std::function<void(StaticFrame&)>& spoil) {
    StaticFramesParams q;
    q.transforms = {laserMount()};
    spoil(q.transforms[0]);
    return named(q.validate());
  };
  EXPECT_EQ(bad([](StaticFrame& f) { f.parent = ""; }), "transforms[0].parent");
  EXPECT_EQ(bad([](StaticFrame& f) { f.child = "/laser"; }), "transforms[0].child");
  EXPECT_EQ(bad([](StaticFrame& f) { f.child = f.parent; }), "transforms[0].child");
  for (const double v : {std::nan(""), std::numeric_limits<double>::infinity()}) {
    EXPECT_EQ(bad([v](StaticFrame& f) { f.z = v; }), "transforms[0].pose") << v;
    EXPECT_EQ(bad([v](StaticFrame& f) { f.roll = v; }), "transforms[0].pose") << v;
  }
  // A second parent for the same frame, and a cycle, which tf2 could not resolve.
  StaticFrame again = laserMount();
  again.parent = "camera";
  p.transforms = {laserMount(), again};
  EXPECT_EQ(named(p.validate()), "transforms[1].child");
  StaticFrame back = laserMount();
  back.parent = "laser", back.child = "mount";
  StaticFrame round = laserMount();
  round.parent = "mount", round.child = "base_link";
  p.transforms = {laserMount(), back, round};
  EXPECT_EQ(named(p.validate()), "transforms");
  round.child = "base_footprint";  // the same chain without the loop
  p.transforms = {laserMount(), back, round};
  EXPECT_EQ(p.validate(), "");
}

// The rotation is R = Rz(yaw) Ry(pitch) Rx(roll), static_transform_publisher's "yaw pitch roll".
// Tolerance 1e-12: the same rotation by Eigen's angle-axis products, to rounding.
TEST(StaticFrames, TransformMessageIsTheChildPoseInTheParent) {
  StaticFrame f = laserMount();
  f.y = -0.02, f.pitch = 0.2, f.roll = -0.1;
  const geometry_msgs::TransformStamped t = point_push::toTransformMsg(f, ros::Time(4.0));
  EXPECT_EQ(t.header.frame_id, "base_link");
  EXPECT_EQ(t.child_frame_id, "laser");
  EXPECT_EQ(t.header.stamp, ros::Time(4.0));
  EXPECT_EQ(t.transform.translation.x, 0.05);
  EXPECT_EQ(t.transform.translation.y, -0.02);
  EXPECT_EQ(t.transform.translation.z, 0.12);
  const auto& q = t.transform.rotation;
  const Eigen::Matrix3d got = Eigen::Quaterniond(q.w, q.x, q.y, q.z).toRotationMatrix();
  const Eigen::Matrix3d want = (Eigen::AngleAxisd(f.yaw, Eigen::Vector3d::UnitZ()) *
                                Eigen::AngleAxisd(f.pitch, Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(f.roll, Eigen::Vector3d::UnitX()))
                                   .toRotationMatrix();
  EXPECT_NEAR((got - want).norm(), 0.0, 1e-12);
}

XmlRpc::XmlRpcValue entry(const std::string& parent, const std::string& child,
                          const std::vector<double>& pose) {
  XmlRpc::XmlRpcValue e;
  e["parent"] = parent;
  e["child"] = child;
  XmlRpc::XmlRpcValue list;
  list.setSize(static_cast<int>(pose.size()));
  for (size_t i = 0; i < pose.size(); ++i) list[static_cast<int>(i)] = pose[i];
  e["pose"] = list;
  return e;
}

/// readParameters on ~transforms = `transforms` set on the master under a fresh namespace.
std::string readFromMaster(const std::string& ns, const XmlRpc::XmlRpcValue& transforms,
                           StaticFramesParams* read) {
  ros::NodeHandle nh(ns);
  nh.setParam("transforms", transforms);
  return point_push::readParameters(nh, read);
}

TEST(StaticFramesParams, ReadFromTheMaster) {
  XmlRpc::XmlRpcValue list;
  list[0] = entry("base_link", "laser", {0.05, -0.02, 0.12, 0.3, 0.0, 0.0});
  list[1] = entry("laser", "laser_optical", {0, 0, 0, 0, 0, 1});  // integers are numbers too
  StaticFramesParams read;
  ASSERT_EQ(readFromMaster("/frames_good", list, &read), "");
  ASSERT_EQ(read.transforms.size(), 2u);
  EXPECT_EQ(read.transforms[0].child, "laser");
  EXPECT_EQ(read.transforms[0].yaw, 0.3);
  EXPECT_EQ(read.transforms[1].parent, "laser");
  EXPECT_EQ(read.transforms[1].roll, 1.0);

  XmlRpc::XmlRpcValue bad;
  bad[0] = entry("base_link", "laser", {0.05, -0.02, 0.12, 0.3, 0.0});  // five numbers
  EXPECT_EQ(named(readFromMaster("/frames_short", bad, &read)), "transforms[0].pose");
  bad[0] = entry("base_link", "laser", {0, 0, 0, 0, 0, 0});
  bad[0]["frame"] = "x";  // a typo'd or extra key
  EXPECT_EQ(named(readFromMaster("/frames_extra", bad, &read)), "transforms[0].frame");
  XmlRpc::XmlRpcValue no_child;
  no_child["parent"] = "base_link";
  no_child["pose"] = entry("", "", {0, 0, 0, 0, 0, 0})["pose"];
  bad[0] = no_child;
  EXPECT_EQ(named(readFromMaster("/frames_no_child", bad, &read)), "transforms[0].child");
  bad[0] = entry("base_link", "laser", {0, 0, 0, 0, 0, 0});
  bad[0]["parent"] = 3;
  EXPECT_EQ(named(readFromMaster("/frames_number", bad, &read)), "transforms[0].parent");
  EXPECT_EQ(named(readFromMaster("/frames_string", XmlRpc::XmlRpcValue("base_link laser"), &read)),
            "transforms");
  ros::NodeHandle("/frames_unknown").setParam("transfroms", list);
  EXPECT_EQ(named(point_push::readParameters(ros::NodeHandle("/frames_unknown"), &read)),
            "transfroms");
}

// The real executable: a bad transform stops it with exit status 1 and a message naming it.
TEST(StaticFramesNodeStartUp, BadTransformExitsOneNamingIt) {
  double timeout = 30.0;
  ros::NodeHandle("~").getParam("exit_timeout", timeout);
  const std::string planner = PLANNER_NODE_EXECUTABLE;  // every node is built beside it
  const std::string node = planner.substr(0, planner.rfind('/') + 1) + "static_frames_node";
  XmlRpc::XmlRpcValue bad;
  bad[0] = entry("base_link", "base_link", {0, 0, 0, 0, 0, 0});
  ros::NodeHandle("/bad_frames").setParam("transforms", bad);
  const std::string command =
      "timeout " + std::to_string(timeout) + " " + node + " __name:=bad_frames 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string output;
  std::array<char, 512> buffer{};
  while (fgets(buffer.data(), buffer.size(), pipe) != nullptr) output += buffer.data();
  const int raw = pclose(pipe);
  ASSERT_TRUE(WIFEXITED(raw)) << output;
  EXPECT_EQ(WEXITSTATUS(raw), 1) << output;
  EXPECT_NE(output.find("/bad_frames/transforms[0].child"), std::string::npos) << output;
}

// --------------------------------------------------------------------------------------
// robot.launch
// --------------------------------------------------------------------------------------
class RobotLaunchTest : public ::testing::Test {
 protected:
  void SetUp() override {
    ros::NodeHandle pnh("~");
    ASSERT_TRUE(pnh.getParam("startup_timeout", startup_timeout_));
    ASSERT_TRUE(pnh.getParam("laser_frame", laser_frame_));
    ASSERT_TRUE(pnh.getParam("laser_pose", laser_pose_));
    ASSERT_EQ(laser_pose_.size(), 4u) << "laser_pose: [x, y, z, yaw]";
    ASSERT_TRUE(pnh.getParam("cmd_vel_topic", cmd_vel_topic_));
    ASSERT_TRUE(pnh.getParam("nodes", nodes_));
  }

  /// Polls `done` every 50 ms for up to startup_timeout.
  bool waitFor(const std::function<bool()>& done) const {
    const ros::WallTime end = ros::WallTime::now() + ros::WallDuration(startup_timeout_);
    while (ros::WallTime::now() < end) {
      if (done()) return true;
      ros::WallDuration(0.05).sleep();
    }
    return done();
  }

  double startup_timeout_ = 0.0;
  std::string laser_frame_, cmd_vel_topic_;
  std::vector<double> laser_pose_;
  std::vector<std::string> nodes_;
};

TEST_F(RobotLaunchTest, EveryNodeIsUp) {
  for (const std::string& name : nodes_) {
    EXPECT_TRUE(waitFor([&] {
      std::vector<std::string> up;
      ros::master::getNodes(up);
      return std::find(up.begin(), up.end(), name) != up.end();
    })) << name
        << " is not registered with the master";
  }
}

// The mount the launch arguments gave, on tf. Tolerance 1e-9: the values pass through the
// launch file's text and a quaternion, exact to rounding.
TEST_F(RobotLaunchTest, TheLaserMountIsOnTf) {
  tf2_ros::Buffer buffer;
  tf2_ros::TransformListener listener(buffer);
  std::string why;
  ASSERT_TRUE(buffer.canTransform("base_link", laser_frame_, ros::Time(0),
                                  ros::Duration(startup_timeout_), &why))
      << "no transform base_link -> " << laser_frame_ << ": " << why;
  const geometry_msgs::TransformStamped t =
      buffer.lookupTransform("base_link", laser_frame_, ros::Time(0));
  EXPECT_NEAR(t.transform.translation.x, laser_pose_[0], 1e-9);
  EXPECT_NEAR(t.transform.translation.y, laser_pose_[1], 1e-9);
  EXPECT_NEAR(t.transform.translation.z, laser_pose_[2], 1e-9);
  const auto& q = t.transform.rotation;
  double roll = 0.0, pitch = 0.0, yaw = 0.0;
  tf2::Matrix3x3(tf2::Quaternion(q.x, q.y, q.z, q.w)).getRPY(roll, pitch, yaw);
  EXPECT_NEAR(yaw, laser_pose_[3], 1e-9);
  EXPECT_NEAR(roll, 0.0, 1e-9);
  EXPECT_NEAR(pitch, 0.0, 1e-9);
}

// The tracker reads `scan`: a scan of nothing (every beam +inf, REP 117) in the laser's frame
// gets a box_state SEARCHING with the scan's stamp.
TEST_F(RobotLaunchTest, TheTrackerAnswersAScan) {
  ros::NodeHandle nh;
  std::mutex mutex;
  std::vector<point_push::BoxState> states;
  ros::Subscriber sub = nh.subscribe<point_push::BoxState>(
      "box_state", 10, [&](const point_push::BoxState::ConstPtr& m) {
        std::lock_guard<std::mutex> lock(mutex);
        states.push_back(*m);
      });
  ros::Publisher pub = nh.advertise<sensor_msgs::LaserScan>("scan", 10);
  ASSERT_TRUE(waitFor([&] { return pub.getNumSubscribers() > 0 && sub.getNumPublishers() > 0; }))
      << "the tracker did not connect to scan and box_state";
  sensor_msgs::LaserScan scan;
  scan.header.frame_id = laser_frame_;
  scan.header.stamp = ros::Time::now();
  scan.angle_min = -1.0f;
  scan.angle_increment = 0.01f;
  scan.angle_max = scan.angle_min + 199 * scan.angle_increment;
  scan.range_min = 0.02f;
  scan.range_max = 5.6f;
  scan.scan_time = 0.1f;
  scan.ranges.assign(200, std::numeric_limits<float>::infinity());
  pub.publish(scan);
  ASSERT_TRUE(waitFor([&] {
    std::lock_guard<std::mutex> lock(mutex);
    return !states.empty();
  })) << "no box_state for the scan";
  std::lock_guard<std::mutex> lock(mutex);
  EXPECT_EQ(states.front().header.stamp, scan.header.stamp);
  EXPECT_EQ(states.front().status, point_push::BoxState::SEARCHING);
}

// The planner answers a plan the thesis's Sec. 3.3.1 case solves in milliseconds.
TEST_F(RobotLaunchTest, ThePlannerAnswers) {
  ros::NodeHandle nh;
  ASSERT_TRUE(ros::service::waitForService("plan_push", ros::Duration(startup_timeout_)));
  point_push::PlanPush srv;
  srv.request.goal.x = 1.0;
  srv.request.goal.y = 0.3;
  ASSERT_TRUE(ros::service::call("plan_push", srv));
  EXPECT_TRUE(srv.response.success) << srv.response.message;
}

// The controller is up (it loaded the feedback table: it advertises only after that), answers
// cancel, and drives Turtlebot 2's velocity topic.
TEST_F(RobotLaunchTest, TheControllerIsUpOnTheBasesVelocityTopic) {
  for (const char* service : {"push_to", "cancel", "load_table"})
    EXPECT_TRUE(ros::service::waitForService(service, ros::Duration(startup_timeout_))) << service;
  std_srvs::Trigger cancel;
  EXPECT_TRUE(ros::service::call("cancel", cancel));
  const auto advertised = [](const std::string& topic) {
    ros::master::V_TopicInfo topics;
    ros::master::getTopics(topics);
    return std::any_of(topics.begin(), topics.end(),
                       [&](const ros::master::TopicInfo& t) { return t.name == topic; });
  };
  EXPECT_TRUE(waitFor([&] { return advertised(cmd_vel_topic_); })) << cmd_vel_topic_;
  EXPECT_TRUE(waitFor([&] { return advertised("/push_status"); }));
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "robot_launch_test");
  ros::NodeHandle keep_node_up;  // the node shuts down when its last NodeHandle goes
  ros::AsyncSpinner spinner(1);  // subscription callbacks and the tf listener while a test waits
  spinner.start();
  const int result = RUN_ALL_TESTS();
  spinner.stop();
  return result;
}
