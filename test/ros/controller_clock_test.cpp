// rostest (test/ros/controller_clock.test): a dead /clock must not leave the robot moving. Under
// use_sim_time the controller's ros::Timer fires only while /clock advances; when the simulator
// (or `rosbag play --clock`) dies, the last cmd_vel stayed on the wire (issue 13, item 12). This
// node is the clock (wall time, 100 Hz), the tracker (box_pose, box_state at 20 Hz) and the base
// (tf odom -> base_link at 50 Hz), as in controller_safety_test.cpp's scenes: the box at the
// origin, the robot 0.5 m behind its contact face, the goal 0.9 m ahead.
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <geometry_msgs/Twist.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <tf2_ros/transform_broadcaster.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

#include "point_push/BoxState.h"
#include "point_push/PushStatus.h"
#include "point_push/PushTo.h"
#include "wait_for.h"

namespace {

struct Received {
  ros::WallTime at;
  double v, omega;
};

class ClockWorld {
 public:
  ClockWorld() {
    clock_pub_ = nh_.advertise<rosgraph_msgs::Clock>("/clock", 10);
    box_pub_ = nh_.advertise<geometry_msgs::PoseWithCovarianceStamped>("box_pose", 10);
    state_pub_ = nh_.advertise<point_push::BoxState>("box_state", 10);
    cmd_sub_ = nh_.subscribe("cmd_vel", 100, &ClockWorld::command, this);
    status_sub_ = nh_.subscribe("push_status", 100, &ClockWorld::status, this);
    thread_ = std::thread([this] { run(); });
  }
  ~ClockWorld() {
    quit_ = true;
    thread_.join();
  }
  void stopClock() { clock_running_ = false; }
  void startClock() { clock_running_ = true; }
  ros::WallTime lastClock() {
    std::lock_guard<std::mutex> lock(mutex_);
    return last_clock_;
  }
  std::vector<Received> commands() {
    std::lock_guard<std::mutex> lock(mutex_);
    return commands_;
  }
  std::vector<point_push::PushStatus> statuses() {
    std::lock_guard<std::mutex> lock(mutex_);
    return statuses_;
  }

 private:
  // The clock, tf and the box from one wall-clock loop: sim time = wall time since start while
  // the clock runs, frozen (nothing published at all) while it is stopped.
  void run() {
    const ros::WallTime t0 = ros::WallTime::now();
    for (int k = 0; !quit_; ++k) {
      ros::WallDuration(0.01).sleep();
      if (!clock_running_) continue;
      const ros::WallTime now_wall = ros::WallTime::now();
      rosgraph_msgs::Clock c;
      c.clock = ros::Time(1000.0 + (now_wall - t0).toSec());
      clock_pub_.publish(c);
      {
        std::lock_guard<std::mutex> lock(mutex_);
        last_clock_ = now_wall;
      }
      if (k % 2 == 0) {
        geometry_msgs::TransformStamped t;
        t.header.stamp = c.clock;
        t.header.frame_id = "odom";
        t.child_frame_id = "base_link";
        t.transform.translation.x = -0.875;
        t.transform.rotation.w = 1.0;
        tf_.sendTransform(t);
      }
      if (k % 5 == 0) {
        geometry_msgs::PoseWithCovarianceStamped m;
        m.header.stamp = c.clock;
        m.header.frame_id = "odom";
        m.pose.pose.orientation.w = 1.0;
        box_pub_.publish(m);
        point_push::BoxState s;
        s.header = m.header;
        s.status = point_push::BoxState::TRACKING;
        s.matched = true;
        s.faces = 2;
        state_pub_.publish(s);
      }
    }
  }
  void command(const geometry_msgs::Twist& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    commands_.push_back({ros::WallTime::now(), m.linear.x, m.angular.z});
  }
  void status(const point_push::PushStatus& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    statuses_.push_back(m);
  }

  ros::NodeHandle nh_;
  tf2_ros::TransformBroadcaster tf_;
  ros::Publisher clock_pub_, box_pub_, state_pub_;
  ros::Subscriber cmd_sub_, status_sub_;
  std::mutex mutex_;
  ros::WallTime last_clock_;
  std::vector<Received> commands_;
  std::vector<point_push::PushStatus> statuses_;
  std::atomic<bool> clock_running_{true}, quit_{false};
  std::thread thread_;
};

ClockWorld* g_world = nullptr;

using point_push_test::waitFor;

TEST(ControllerClock, ADeadClockStopsTheRobot) {
  ros::NodeHandle pnh("~");
  double service_timeout = 0.0, stop_latency = 0.0;
  ASSERT_TRUE(pnh.getParam("service_timeout", service_timeout));
  ASSERT_TRUE(pnh.getParam("stop_latency", stop_latency));
  ClockWorld& w = *g_world;
  ASSERT_TRUE(ros::service::waitForService("push_to", ros::Duration(service_timeout)));
  ASSERT_TRUE(waitFor([&] { return !w.statuses().empty(); }, 10.0))
      << "no push_status: is the clock reaching it?";
  ros::WallDuration(0.3).sleep();  // box poses and tf in the controller's buffers

  point_push::PushTo srv;
  srv.request.goal.header.frame_id = "odom";
  srv.request.goal.pose.position.x = 0.9;
  srv.request.goal.pose.orientation.w = 1.0;
  ASSERT_TRUE(ros::service::call("push_to", srv));
  ASSERT_TRUE(srv.response.success) << srv.response.message;
  ASSERT_TRUE(waitFor(
      [&] {
        const auto c = w.commands();
        return !c.empty() && (c.back().v != 0.0 || c.back().omega != 0.0);
      },
      3.0))
      << "the approach never moved the robot";

  w.stopClock();
  ros::WallDuration(0.02).sleep();  // the loop's last publication is done
  const ros::WallTime stopped = w.lastClock();
  ASSERT_TRUE(waitFor(
      [&] {
        const auto c = w.commands();
        return !c.empty() && c.back().v == 0.0 && c.back().omega == 0.0 && c.back().at > stopped;
      },
      3.0))
      << "cmd_vel not zero 3 s after /clock stopped";
  const auto c = w.commands();
  const double latency = (c.back().at - stopped).toSec();
  std::printf("[ MEASURED ] zero cmd_vel %.3f s (wall) after the last /clock\n", latency);
  EXPECT_LE(latency, stop_latency);
  // Nothing but zeros while the clock is dead (1 s).
  const size_t zero_at = c.size() - 1;
  ros::WallDuration(1.0).sleep();
  const auto later = w.commands();
  for (size_t i = zero_at; i < later.size(); ++i)
    EXPECT_TRUE(later[i].v == 0.0 && later[i].omega == 0.0);

  // The clock back: the push stays stopped (STOPPED, the watchdog's reason), the robot standing.
  const size_t before = w.statuses().size();
  w.startClock();
  ASSERT_TRUE(waitFor([&] { return w.statuses().size() > before + 5; }, 3.0))
      << "no ticks after the clock resumed";
  const auto statuses = w.statuses();
  EXPECT_EQ(statuses.back().phase, point_push::PushStatus::STOPPED);
  EXPECT_NE(statuses.back().reason.find("no control tick"), std::string::npos)
      << statuses.back().reason;
  const auto after = w.commands();
  for (size_t i = zero_at; i < after.size(); ++i)
    EXPECT_TRUE(after[i].v == 0.0 && after[i].omega == 0.0);
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "controller_clock_test");
  ros::NodeHandle keep_node_up;
  ros::AsyncSpinner spinner(2);
  spinner.start();
  int result = 1;
  {
    ClockWorld world;
    g_world = &world;
    result = RUN_ALL_TESTS();
    g_world = nullptr;
  }
  spinner.stop();
  return result;
}
