// rostest (test/ros/controller_safety.test): the controller node's safety stops and refusals,
// without the simulator. This node plays the tracker and the base: it broadcasts tf
// odom -> base_link (50 Hz) and publishes box_pose and box_state (20 Hz, stamped now), records
// every cmd_vel and push_status, and calls push_to, cancel and load_table. The robot does not
// move (the pose is broadcast, not integrated from cmd_vel): each case places it where the phase
// under test begins. Tolerances and limits are <param>s of the .test file; the scenes are here.
//
// Scenes, odom frame (config/box.yaml: 0.3 m square box, contact at the -x face centre
// (-0.15, 0); the tip centre at (0.215, 0) in base_link, radius 0.01): the box at the origin, the
// goal 0.9 m ahead of it (goal frame: the box starts at x = -0.9, inside config/default.table's
// domain, which starts at x = -1).
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <geometry_msgs/Twist.h>
#include <gtest/gtest.h>
#include <ros/ros.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/transform_broadcaster.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <future>
#include <iterator>
#include <limits>
#include <memory>
#include <mutex>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "point_push/BoxState.h"
#include "point_push/LoadTable.h"
#include "point_push/PushStatus.h"
#include "point_push/PushTo.h"
#include "wait_for.h"

namespace {

using point_push::BoxState;
using point_push::PushStatus;

struct Pose2 {
  double x, y, theta;  // [m, m, rad]
};

constexpr Pose2 kBox{0.0, 0.0, 0.0};
constexpr Pose2 kGoal{0.9, 0.0, 0.0};
// Heading +x, the tip's surface 0.5 m behind the contact face: x = -0.15 - 0.5 - 0.01 - 0.215.
// The pre-contact pose (tip 0.12 m behind the face, x = -0.495) is 0.38 m ahead: APPROACH,
// driving straight at approach_speed.
constexpr Pose2 kRobotBehind{-0.875, 0.0, 0.0};
// Heading +x, the tip touching the face: x = -0.15 - 0.01 - 0.215. Lined up with no gap, the
// supervisor goes APPROACH -> CONTACT -> PUSH in its first tick.
constexpr Pose2 kRobotTouching{-0.375, 0.0, 0.0};
// The box pushed away from the touching robot by 0.1 m: the gap (0.1 m) exceeds
// contact_loss_distance (0.04 m).
constexpr Pose2 kBoxAway{0.1, 0.0, 0.0};

geometry_msgs::Quaternion quaternion(double yaw) {
  geometry_msgs::Quaternion q;
  q.z = std::sin(yaw / 2.0);
  q.w = std::cos(yaw / 2.0);
  return q;
}

struct Command {
  ros::Time received;
  double v, omega;
  bool zero() const { return v == 0.0 && omega == 0.0; }  // exactly: "zero" means zero
};

struct Status {
  ros::Time received, stamp;
  uint8_t phase;
  std::string reason;
};

// Plays the tracker and the base, and records what the controller publishes. Its timers and
// subscribers run on an AsyncSpinner, so they go on while a test waits or calls a service.
class World {
 public:
  World() {
    ros::NodeHandle pnh("~");
    for (const auto& [name, value] :
         {std::pair<const char*, double*>{"service_timeout", &service_timeout},
          {"call_timeout", &call_timeout},
          {"stop_latency", &stop_latency},
          {"measurement_allowance", &measurement_allowance},
          {"max_linear", &max_linear},
          {"max_angular", &max_angular}}) {
      if (!pnh.getParam(name, *value)) missing += std::string(" ") + name;
    }
    if (!pnh.getParam("controller_ns", controller_ns)) missing += " controller_ns";
    if (!pnh.getParam("table_file", table_file)) missing += " table_file";
    box_pose_pub_ = nh_.advertise<geometry_msgs::PoseWithCovarianceStamped>("box_pose", 10);
    box_state_pub_ = nh_.advertise<BoxState>("box_state", 10);
    cmd_sub_ = nh_.subscribe("cmd_vel", 100, &World::commandCallback, this);
    status_sub_ = nh_.subscribe("push_status", 100, &World::statusCallback, this);
    tf_timer_ =
        nh_.createWallTimer(ros::WallDuration(1.0 / 50.0), [this](const ros::WallTimerEvent&) {
          std::lock_guard<std::mutex> lock(mutex_);
          geometry_msgs::TransformStamped t;
          t.header.stamp = ros::Time::now();
          t.header.frame_id = "odom";
          t.child_frame_id = "base_link";
          t.transform.translation.x = robot_.x;
          t.transform.translation.y = robot_.y;
          t.transform.rotation = quaternion(robot_.theta);
          tf_.sendTransform(t);
        });
    box_timer_ =
        nh_.createWallTimer(ros::WallDuration(1.0 / 20.0), [this](const ros::WallTimerEvent&) {
          std::lock_guard<std::mutex> lock(mutex_);
          // box_state from the first box pose on, box_pose while it is being published
          if (!last_box_stamp_.isZero()) publishBoxLocked(publish_box_);
        });
  }

  void setRobot(const Pose2& p) {
    std::lock_guard<std::mutex> lock(mutex_);
    robot_ = p;
  }
  /// Starts (or keeps) publishing `p` and publishes it now; returns its stamp.
  ros::Time publishBox(const Pose2& p) {
    std::lock_guard<std::mutex> lock(mutex_);
    box_ = p;
    publish_box_ = true;
    return publishBoxLocked();
  }
  /// Stops publishing box_pose (box_state goes on); returns the stamp of the last one published.
  ros::Time stopBox() {
    std::lock_guard<std::mutex> lock(mutex_);
    publish_box_ = false;
    return last_box_stamp_;
  }
  /// Publishes box_state with `status` from now on, the first one now; returns its stamp.
  ros::Time setBoxStatus(uint8_t status) {
    std::lock_guard<std::mutex> lock(mutex_);
    box_status_ = status;
    return publishBoxLocked(false);
  }
  bool boxEverPublished() {
    std::lock_guard<std::mutex> lock(mutex_);
    return !last_box_stamp_.isZero();
  }

  std::vector<Command> commandsSince(const ros::Time& t) {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<Command> out;
    for (const Command& c : commands_)
      if (c.received >= t) out.push_back(c);
    return out;
  }
  std::vector<Status> statusesSince(const ros::Time& t) {
    std::lock_guard<std::mutex> lock(mutex_);
    std::vector<Status> out;
    for (const Status& s : statuses_)
      if (s.received >= t) out.push_back(s);
    return out;
  }
  size_t commandCount() {
    std::lock_guard<std::mutex> lock(mutex_);
    return commands_.size();
  }
  std::vector<std::string> violations() {
    std::lock_guard<std::mutex> lock(mutex_);
    return violations_;
  }

  // From the .test file.
  double service_timeout = 0.0, call_timeout = 0.0;        // [s]
  double stop_latency = 0.0, measurement_allowance = 0.0;  // [s]
  double max_linear = 0.0, max_angular = 0.0;              // [m/s], [rad/s]
  std::string controller_ns, table_file;
  std::string missing;  // names of missing <param>s

 private:
  // box_pose (unless only the state is asked for) and box_state, stamped now.
  ros::Time publishBoxLocked(bool pose = true) {
    const ros::Time now = ros::Time::now();
    if (pose) {
      geometry_msgs::PoseWithCovarianceStamped m;
      m.header.stamp = now;
      m.header.frame_id = "odom";
      m.pose.pose.position.x = box_.x;
      m.pose.pose.position.y = box_.y;
      m.pose.pose.orientation = quaternion(box_.theta);
      box_pose_pub_.publish(m);
      last_box_stamp_ = now;
    }
    BoxState s;
    s.header.stamp = now;
    s.header.frame_id = "odom";
    s.status = box_status_;
    s.pose.x = box_.x, s.pose.y = box_.y, s.pose.theta = box_.theta;
    s.matched = box_status_ == BoxState::TRACKING;
    s.faces = s.matched ? 2 : 0;
    box_state_pub_.publish(s);
    return now;
  }

  // Case 7: every command finite and within config/controller.yaml's limits, the unused
  // components zero.
  void commandCallback(const geometry_msgs::Twist& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    commands_.push_back({ros::Time::now(), m.linear.x, m.angular.z});
    const double all[] = {m.linear.x,  m.linear.y,  m.linear.z,
                          m.angular.x, m.angular.y, m.angular.z};
    bool finite = true;
    for (double x : all) finite = finite && std::isfinite(x);
    if (!finite || std::abs(m.linear.x) > max_linear || std::abs(m.angular.z) > max_angular ||
        m.linear.y != 0.0 || m.linear.z != 0.0 || m.angular.x != 0.0 || m.angular.y != 0.0) {
      std::ostringstream s;
      s << "cmd_vel linear (" << m.linear.x << ", " << m.linear.y << ", " << m.linear.z
        << ") angular (" << m.angular.x << ", " << m.angular.y << ", " << m.angular.z << ")";
      violations_.push_back(s.str());
    }
  }
  void statusCallback(const PushStatus& m) {
    std::lock_guard<std::mutex> lock(mutex_);
    statuses_.push_back({ros::Time::now(), m.header.stamp, m.phase, m.reason});
  }

  ros::NodeHandle nh_;
  tf2_ros::TransformBroadcaster tf_;
  ros::Publisher box_pose_pub_, box_state_pub_;
  ros::Subscriber cmd_sub_, status_sub_;
  ros::WallTimer tf_timer_, box_timer_;
  std::mutex mutex_;
  Pose2 robot_ = kRobotBehind, box_ = kBox;
  bool publish_box_ = false;
  uint8_t box_status_ = BoxState::TRACKING;
  ros::Time last_box_stamp_;
  std::vector<Command> commands_;
  std::vector<Status> statuses_;
  std::vector<std::string> violations_;
};

World* g_world = nullptr;

using point_push_test::waitFor;

// roscpp's service calls have no timeout: the call runs on its own thread, abandoned (and the
// test failed) if it does not answer within `wall_seconds`.
template <class Service>
bool call(const std::string& name, Service* service, double wall_seconds) {
  auto shared = std::make_shared<Service>(*service);
  auto answered = std::make_shared<std::promise<bool>>();
  std::future<bool> result = answered->get_future();
  std::thread([name, shared, answered] {
    answered->set_value(ros::service::call(name, *shared));
  }).detach();
  if (result.wait_for(std::chrono::duration<double>(wall_seconds)) != std::future_status::ready)
    return false;
  if (!result.get()) return false;
  *service = *shared;
  return true;
}

point_push::PushTo pushTo(const Pose2& goal, const std::string& frame = "odom") {
  point_push::PushTo srv;
  srv.request.goal.header.frame_id = frame;
  srv.request.goal.pose.position.x = goal.x;
  srv.request.goal.pose.position.y = goal.y;
  srv.request.goal.pose.orientation = quaternion(goal.theta);
  return srv;
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

class ControllerSafetyTest : public testing::Test {
 protected:
  void SetUp() override {
    ASSERT_NE(g_world, nullptr);
    w_ = g_world;
    ASSERT_TRUE(w_->missing.empty()) << "missing <param>s:" << w_->missing;
    ASSERT_TRUE(ros::service::waitForService("push_to", ros::Duration(w_->service_timeout)))
        << "no push_to service after " << w_->service_timeout << " s";
    ASSERT_TRUE(waitFor(
        [&] { return !w_->statusesSince(ros::Time::now() - ros::Duration(0.5)).empty(); }, 10.0))
        << "no push_status from the controller";
    violations_before_ = w_->violations().size();
  }

  void TearDown() override {
    const auto v = w_->violations();
    for (size_t i = violations_before_; i < v.size() && i < violations_before_ + 5; ++i)
      ADD_FAILURE() << "out of limits or not finite: " << v[i];
    std_srvs::Trigger cancel;
    EXPECT_TRUE(call("cancel", &cancel, w_->call_timeout));
    w_->setBoxStatus(BoxState::TRACKING);
  }

  /// The robot at `robot`, the box at kBox publishing, TRACKING; returns once the controller has
  /// had 0.3 s of it (six box poses, 15 robot poses).
  void scene(const Pose2& robot) {
    w_->setRobot(robot);
    w_->setBoxStatus(BoxState::TRACKING);
    w_->publishBox(kBox);
    ros::WallDuration(0.3).sleep();
  }

  /// push_to `goal`: ASSERTs an answer; returns the response.
  point_push::PushTo::Response push(const Pose2& goal, const std::string& frame = "odom") {
    point_push::PushTo srv = pushTo(goal, frame);
    const bool answered = call("push_to", &srv, w_->call_timeout);
    EXPECT_TRUE(answered) << "push_to did not answer within " << w_->call_timeout
                          << " s (node dead?)";
    if (!answered) srv.response.message = "(no answer)";
    return srv.response;
  }

  point_push::LoadTable::Response loadTable(const std::string& path) {
    point_push::LoadTable srv;
    srv.request.path = path;
    const bool answered = call("load_table", &srv, w_->call_timeout);
    EXPECT_TRUE(answered) << "load_table did not answer within " << w_->call_timeout
                          << " s (node dead?)";
    if (!answered) srv.response.message = "(no answer)";
    return srv.response;
  }

  /// Waits (2 s at most) for a non-zero cmd_vel after `since` and a status in `phase`.
  bool moving(const ros::Time& since, uint8_t phase) {
    return waitFor(
        [&] {
          bool command = false, status = false;
          for (const Command& c : w_->commandsSince(since)) command = command || !c.zero();
          for (const Status& s : w_->statusesSince(since)) status = status || s.phase == phase;
          return command && status;
        },
        2.0);
  }

  /// The receipt time of the first exactly-zero cmd_vel after `since` (2 s at most, else zero
  /// time); EXPECTs that every command after it, for `hold` seconds, is zero too.
  ros::Time zeroAfter(const ros::Time& since, double hold = 0.5) {
    ros::Time at;
    waitFor(
        [&] {
          for (const Command& c : w_->commandsSince(since))
            if (c.zero()) return at = c.received, true;
          return false;
        },
        2.0);
    if (at.isZero()) return at;
    ros::WallDuration(hold).sleep();
    const auto after = w_->commandsSince(at);
    EXPECT_GE(after.size(), static_cast<size_t>(hold * 20.0 / 2.0))
        << "the controller stopped ticking";
    for (const Command& c : after)
      EXPECT_TRUE(c.zero()) << "cmd_vel (" << c.v << ", " << c.omega << ") after the stop";
    return at;
  }

  /// The first STOPPED status after `since` (there must be one by now).
  Status stoppedAfter(const ros::Time& since) {
    for (const Status& s : w_->statusesSince(since))
      if (s.phase == PushStatus::STOPPED) return s;
    ADD_FAILURE() << "no STOPPED push_status";
    return Status{};
  }

  /// Every command received from `since` for `seconds` is zero (and there were some).
  void expectStill(const ros::Time& since, double seconds) {
    ros::WallDuration(seconds).sleep();
    const auto commands = w_->commandsSince(since);
    EXPECT_GE(commands.size(), static_cast<size_t>(seconds * 20.0 / 2.0))
        << "the controller stopped ticking";
    for (const Command& c : commands)
      EXPECT_TRUE(c.zero()) << "cmd_vel (" << c.v << ", " << c.omega << ")";
  }

  World* w_ = nullptr;
  size_t violations_before_ = 0;
};

// Case 2: no box pose, or a stale one: push_to is refused and the robot does not move.
TEST_F(ControllerSafetyTest, PushWithoutAFreshBoxPoseIsRefused) {
  if (w_->boxEverPublished()) {
    std::printf(
        "[ NOTE     ] a box pose was published before this case: 'before any box pose' not "
        "checked\n");
  } else {
    // tf is broadcast from the start; until the controller's listener has it, push_to is refused
    // for the robot pose instead: retry for that (2 s at most).
    point_push::PushTo::Response r;
    waitFor([&] { return r = push(kGoal), !contains(r.message, "robot pose"); }, 2.0);
    const ros::Time refused = ros::Time::now();
    EXPECT_FALSE(r.success);
    EXPECT_TRUE(contains(r.message, "box")) << r.message;
    expectStill(refused, 0.5);
  }

  // A pose, then none for twice box_timeout (config/controller.yaml): stale.
  scene(kRobotBehind);
  double box_timeout = 0.0;
  ASSERT_TRUE(ros::param::get(w_->controller_ns + "/box_timeout", box_timeout));
  w_->stopBox();
  ros::WallDuration(2.0 * box_timeout).sleep();
  point_push::PushTo::Response r = push(kGoal);
  const ros::Time refused = ros::Time::now();
  EXPECT_FALSE(r.success);
  EXPECT_FALSE(r.message.empty());
  EXPECT_TRUE(contains(r.message, "old")) << r.message;
  expectStill(refused, 0.5);

  // The same request with the pose flowing again is accepted: the refusals were the box's.
  scene(kRobotBehind);
  r = push(kGoal);
  EXPECT_TRUE(r.success) << r.message;
}

// Case 1: accepted, approaching; the box pose stops coming: zero within stop_latency of the
// last one, STOPPED "stale".
TEST_F(ControllerSafetyTest, StaleBoxPoseStops) {
  scene(kRobotBehind);
  const ros::Time asked = ros::Time::now();
  const auto r = push(kGoal);
  ASSERT_TRUE(r.success) << r.message;
  ASSERT_TRUE(moving(asked, PushStatus::APPROACH)) << "no approach command after push_to";

  // The last box pose is published now, after moving() has seen the approach: a pose stamp from
  // the 20 Hz timer could predate the push_to call, and the stopped controller's zero commands and
  // "cancelled" statuses from the previous case would then count as answers to this one.
  w_->publishBox(kBox);
  const ros::Time last = w_->stopBox();
  const ros::Time zero = zeroAfter(last);
  ASSERT_FALSE(zero.isZero()) << "cmd_vel not zero 2 s after the last box pose";
  const double latency = (zero - last).toSec();
  const Status s = stoppedAfter(last);
  std::printf(
      "[ MEASURED ] stale box pose: zero cmd_vel received %.4f s after the last box pose (its tick "
      "%.4f s)\n",
      latency, (s.stamp - last).toSec());
  EXPECT_LE(latency, w_->stop_latency + w_->measurement_allowance);
  EXPECT_TRUE(contains(s.reason, "stale")) << s.reason;
}

// Case 3: pushing; the box jumps 0.1 m away from the tip: zero within stop_latency, STOPPED
// "contact".
TEST_F(ControllerSafetyTest, LostContactStops) {
  scene(kRobotTouching);
  const ros::Time asked = ros::Time::now();
  const auto r = push(kGoal);
  ASSERT_TRUE(r.success) << r.message;
  // PUSH within a few ticks (2 s at most here); its first commands are small (the base's
  // acceleration limits from rest) but not zero.
  ASSERT_TRUE(moving(asked, PushStatus::PUSH))
      << "not pushing after push_to with the tip on the face";

  const ros::Time jumped = w_->publishBox(kBoxAway);
  const ros::Time zero = zeroAfter(jumped);
  ASSERT_FALSE(zero.isZero()) << "cmd_vel not zero 2 s after the contact was lost";
  const double latency = (zero - jumped).toSec();
  std::printf("[ MEASURED ] lost contact: zero cmd_vel %.4f s after the jump\n", latency);
  EXPECT_LE(latency, w_->stop_latency);
  const Status s = stoppedAfter(jumped);
  EXPECT_TRUE(contains(s.reason, "contact")) << s.reason;
}

// Case 4: approaching; the tracker says LOST (box_pose still coming): zero within stop_latency.
TEST_F(ControllerSafetyTest, TrackerLostStops) {
  scene(kRobotBehind);
  const ros::Time asked = ros::Time::now();
  const auto r = push(kGoal);
  ASSERT_TRUE(r.success) << r.message;
  ASSERT_TRUE(moving(asked, PushStatus::APPROACH));

  const ros::Time lost = w_->setBoxStatus(BoxState::LOST);
  const ros::Time zero = zeroAfter(lost);
  ASSERT_FALSE(zero.isZero()) << "cmd_vel not zero 2 s after box_state LOST";
  const double latency = (zero - lost).toSec();
  std::printf("[ MEASURED ] tracker LOST: zero cmd_vel %.4f s after it\n", latency);
  EXPECT_LE(latency, w_->stop_latency);
  const Status s = stoppedAfter(lost);
  EXPECT_TRUE(contains(s.reason, "lost")) << s.reason;

  // While LOST a new push is refused too.
  const auto again = push(kGoal);
  EXPECT_FALSE(again.success);
  EXPECT_FALSE(again.message.empty());
}

// Case 5: approaching; cancel: zero within stop_latency, STOPPED "cancelled".
TEST_F(ControllerSafetyTest, CancelStops) {
  scene(kRobotBehind);
  const ros::Time asked = ros::Time::now();
  const auto r = push(kGoal);
  ASSERT_TRUE(r.success) << r.message;
  ASSERT_TRUE(moving(asked, PushStatus::APPROACH));

  const ros::Time cancelled = ros::Time::now();
  std_srvs::Trigger cancel;
  ASSERT_TRUE(call("cancel", &cancel, w_->call_timeout));
  EXPECT_TRUE(cancel.response.success) << cancel.response.message;
  const ros::Time zero = zeroAfter(cancelled);
  ASSERT_FALSE(zero.isZero()) << "cmd_vel not zero 2 s after cancel";
  const double latency = (zero - cancelled).toSec();
  std::printf("[ MEASURED ] cancel: zero cmd_vel %.4f s after the call\n", latency);
  EXPECT_LE(latency, w_->stop_latency);
  EXPECT_EQ(stoppedAfter(cancelled).reason, "cancelled");
}

// Case 6: bad requests get an error response (not a failed call), nothing moves, and the node
// goes on serving.
TEST_F(ControllerSafetyTest, BadRequestsAreRefusedAndTheNodeKeepsRunning) {
  scene(kRobotBehind);
  const ros::Time start = ros::Time::now();
  {
    SCOPED_TRACE("NaN in the goal");
    const auto r = push({std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0});
    EXPECT_FALSE(r.success);
    EXPECT_FALSE(r.message.empty());
  }
  {
    SCOPED_TRACE("goal in an unknown frame");
    const auto r = push(kGoal, "no_such_frame");
    EXPECT_FALSE(r.success);
    EXPECT_TRUE(contains(r.message, "no_such_frame")) << r.message;
  }
  {
    // Goal frame: the box at x = +3 m, the table's domain ends at its samples' x max (0) + 0.1.
    SCOPED_TRACE("box start outside the table's domain (goal 3 m behind it)");
    const auto r = push({-3.0, 0.0, 0.0});
    EXPECT_FALSE(r.success);
    EXPECT_TRUE(contains(r.message, "domain")) << r.message;
  }
  {
    SCOPED_TRACE("load_table: no such file");
    const auto r = loadTable("/nonexistent/controller_safety.table");
    EXPECT_FALSE(r.success);
    EXPECT_FALSE(r.message.empty());
  }

  // Copies of the controller's table in /tmp: intact, and with one digit of one sample changed.
  std::ifstream in(w_->table_file);
  ASSERT_TRUE(in) << w_->table_file;
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  size_t sample = 0;
  for (size_t i = 0; i < lines.size() && sample == 0; ++i)
    if (lines[i].rfind("samples ", 0) == 0) sample = i + 10;  // the tenth sample line
  ASSERT_TRUE(sample > 0 && sample + 1 < lines.size()) << "no samples in " << w_->table_file;
  const std::string base = "/tmp/controller_safety_" + std::to_string(getpid());
  const std::string intact = base + "_intact.table", corrupted = base + "_corrupted.table";
  const auto write = [&](const std::string& path) {
    std::ofstream out(path);
    for (const std::string& line : lines) out << line << '\n';
    return static_cast<bool>(out);
  };
  ASSERT_TRUE(write(intact));
  const size_t digit = lines[sample].find_last_of("0123456789");
  ASSERT_NE(digit, std::string::npos);
  const std::string original = lines[sample];
  lines[sample][digit] =
      lines[sample][digit] == '9' ? '8' : static_cast<char>(lines[sample][digit] + 1);
  ASSERT_TRUE(write(corrupted));
  {
    SCOPED_TRACE("load_table: one digit changed (" + original + " -> " + lines[sample] + ")");
    const auto r = loadTable(corrupted);
    EXPECT_FALSE(r.success);
    EXPECT_TRUE(contains(r.message, "checksum")) << r.message;
  }
  {
    SCOPED_TRACE("load_table: the intact copy (control: the refusal above was the digit's)");
    const auto r = loadTable(intact);
    EXPECT_TRUE(r.success) << r.message;
  }
  std::remove(intact.c_str());
  std::remove(corrupted.c_str());
  expectStill(start, 0.2);  // nothing above moved the robot

  {
    SCOPED_TRACE("load_table while a push is running");
    const ros::Time asked = ros::Time::now();
    const auto p = push(kGoal);
    ASSERT_TRUE(p.success) << p.message;
    ASSERT_TRUE(moving(asked, PushStatus::APPROACH));
    const auto r = loadTable(w_->table_file);
    EXPECT_FALSE(r.success);
    EXPECT_TRUE(contains(r.message, "running")) << r.message;
    ASSERT_TRUE(moving(ros::Time::now(), PushStatus::APPROACH))
        << "the refused load_table disturbed the push";
    std_srvs::Trigger cancel;
    ASSERT_TRUE(call("cancel", &cancel, w_->call_timeout));
  }

  // Alive: a valid push from another pose (facing away: the approach turns first, at
  // approach_angular_speed) is accepted and drives.
  scene({-0.875, 0.3, 2.5});
  const ros::Time asked = ros::Time::now();
  const auto r = push(kGoal);
  EXPECT_TRUE(r.success) << r.message;
  EXPECT_TRUE(moving(asked, PushStatus::APPROACH)) << "no approach command after the bad requests";
}

// Issue 13, items 1 and 8: a goal at 1e300 m killed the node (SIGFPE in the table's exact
// arithmetic); an all-zero quaternion was taken as yaw 0 and (0, 0, 5, 5) as 135 deg (it is 90).
TEST_F(ControllerSafetyTest, AbsurdAndMalformedGoalsAreAnsweredAndTheNodeLives) {
  scene(kRobotBehind);
  const ros::Time start = ros::Time::now();
  for (const Pose2& absurd :
       {Pose2{1e300, 0.0, 0.0}, Pose2{0.0, -1e300, 0.0}, Pose2{1e200, 1e200, 0.0},
        Pose2{1e9, 0.0, 0.0}, Pose2{0.9, 0.0, 1e300}}) {
    SCOPED_TRACE("goal (" + std::to_string(absurd.x) + ", " + std::to_string(absurd.y) + ", " +
                 std::to_string(absurd.theta) + ")");
    const auto r = push(absurd);
    EXPECT_FALSE(r.success);
    EXPECT_FALSE(r.message.empty());
  }
  {
    SCOPED_TRACE("all-zero quaternion (no orientation given)");
    point_push::PushTo srv = pushTo(kGoal);
    srv.request.goal.pose.orientation = geometry_msgs::Quaternion();
    ASSERT_TRUE(call("push_to", &srv, w_->call_timeout)) << "no answer (node dead?)";
    EXPECT_FALSE(srv.response.success);
    EXPECT_TRUE(contains(srv.response.message, "zero norm")) << srv.response.message;
  }
  expectStill(start, 0.2);  // nothing above moved the robot
  {
    // A goal 0.9 m ahead turned by 90 deg, written as the non-unit (0, 0, 5, 5). In the table's
    // domain (|theta| <= pi/2 + 0.2 rad margin) as 90 deg and as the 135 deg it was misread as.
    SCOPED_TRACE("non-unit quaternion (0, 0, 5, 5)");
    point_push::PushTo srv = pushTo({0.9, 0.0, 0.0});
    srv.request.goal.pose.orientation.z = 5.0;
    srv.request.goal.pose.orientation.w = 5.0;
    ASSERT_TRUE(call("push_to", &srv, w_->call_timeout)) << "no answer (node dead?)";
    ASSERT_TRUE(srv.response.success) << srv.response.message;
    PushStatus status;
    bool got_status = false;
    const auto sub = ros::NodeHandle().subscribe<PushStatus>("push_status", 10,
                                                             [&](const PushStatus::ConstPtr& m) {
                                                               if (m->phase == PushStatus::APPROACH)
                                                                 status = *m, got_status = true;
                                                             });
    ASSERT_TRUE(waitFor([&] { return got_status; }, 2.0))
        << "no APPROACH status after the accepted goal";
    EXPECT_NEAR(status.goal.theta, M_PI / 2, 1e-9) << "the goal's heading";
  }
}

// Issue 13, item 7: load_table read the file on the spinner thread with the mutex held, so a
// 100 MB file stopped cmd_vel and push_status for 1.5 s and /dev/zero for 10 s. Now the tick goes
// on: push_status keeps its 40 Hz while each load is answered. Tolerance: no gap between two
// statuses over 0.15 s (six ticks: scheduling on a loaded 2-core machine, not the load).
TEST_F(ControllerSafetyTest, LoadTableDoesNotStallTheControlLoop) {
  scene(kRobotBehind);
  const std::string big = "/tmp/controller_safety_" + std::to_string(getpid()) + "_big.table";
  {
    std::ofstream out(big, std::ios::binary);
    out << "POINT_PUSH_TABLE 1\n";
    const std::string line(1023, '7');
    for (int i = 0; i < 100 * 1024; ++i) out << line << '\n';  // 100 MiB
    ASSERT_TRUE(static_cast<bool>(out)) << "cannot write " << big;
  }
  for (const std::string& path : {big, std::string("/dev/zero")}) {
    SCOPED_TRACE("load_table " + path);
    const ros::Time asked = ros::Time::now();
    const auto r = loadTable(path);
    const ros::Time answered = ros::Time::now();
    EXPECT_FALSE(r.success);
    EXPECT_FALSE(r.message.empty());
    ros::WallDuration(0.1).sleep();
    const auto statuses = w_->statusesSince(asked);
    ASSERT_GE(statuses.size(), 2u);
    double worst = 0.0;
    for (size_t i = 1; i < statuses.size() && statuses[i].received <= answered; ++i)
      worst = std::max(worst, (statuses[i].received - statuses[i - 1].received).toSec());
    std::printf("[ MEASURED ] load_table %s: answered in %.3f s, longest push_status gap %.3f s\n",
                path.c_str(), (answered - asked).toSec(), worst);
    EXPECT_LE(worst, 0.15);
  }
  std::remove(big.c_str());
}

// Issue 13, the fuzz suite's controller part: a fixed-seed stream of random and hostile
// push_to, cancel and load_table requests (numbers from ordinary to 1e308, NaN and inf; zero,
// non-unit and NaN quaternions; empty, unknown and odd frames; missing, special and real files).
// Every one is answered within call_timeout, the node keeps ticking, and after a cancel the
// robot stands. Each command is checked against the limits all along (Case 7).
TEST_F(ControllerSafetyTest, RandomRequestsAreAllAnsweredAndTheRobotStopsAfter) {
  scene(kRobotBehind);
  std::mt19937 rng(20261218);
  const double nan = std::numeric_limits<double>::quiet_NaN(),
               inf = std::numeric_limits<double>::infinity();
  const double hostile[] = {0.0,    -0.0, 1e-300, -1e-300, 1e300, -1e300, 1e308,
                            -1e308, 1e9,  -1e9,   nan,     inf,   -inf};
  const auto number = [&] {
    const int kind = std::uniform_int_distribution<int>(0, 2)(rng);
    if (kind == 0)
      return hostile[std::uniform_int_distribution<size_t>(0, std::size(hostile) - 1)(rng)];
    if (kind == 1)
      return std::uniform_real_distribution<double>(-2.0, 2.0)(rng);  // often a valid goal
    return std::uniform_real_distribution<double>(-1.0, 1.0)(rng) *
           std::pow(10.0, std::uniform_int_distribution<int>(-8, 12)(rng));
  };
  const std::string frames[] = {"odom",  "",          "base_link",          "no_such_frame",
                                "/odom", "odom odom", std::string(300, 'f')};
  const std::string paths[] = {"",          "/nonexistent.table", "/tmp",
                               "/dev/null", "/proc/self/status",  w_->table_file};
  int answered = 0, accepted = 0, calls = 0;
  for (int k = 0; k < 300; ++k) {
    const int what = std::uniform_int_distribution<int>(0, 9)(rng);
    ++calls;
    if (k % 10 == 0) {
      // A valid goal near kGoal now and then: accepted pushes, preempted by the stream.
      point_push::PushTo srv =
          pushTo({kGoal.x + std::uniform_real_distribution<double>(-0.1, 0.1)(rng),
                  std::uniform_real_distribution<double>(-0.1, 0.1)(rng),
                  std::uniform_real_distribution<double>(-0.3, 0.3)(rng)});
      if (call("push_to", &srv, w_->call_timeout)) {
        ++answered;
        accepted += srv.response.success;
      } else {
        ADD_FAILURE() << "push_to " << k << " not answered within " << w_->call_timeout << " s";
      }
    } else if (what < 7) {
      point_push::PushTo srv;
      srv.request.goal.header.frame_id =
          frames[std::uniform_int_distribution<size_t>(0, std::size(frames) - 1)(rng)];
      srv.request.goal.pose.position.x = number();
      srv.request.goal.pose.position.y = number();
      srv.request.goal.pose.position.z = number();
      auto& q = srv.request.goal.pose.orientation;
      if (std::uniform_int_distribution<int>(0, 1)(rng)) {
        q = quaternion(number());
      } else {
        q.x = number(), q.y = number(), q.z = number(), q.w = number();
      }
      if (call("push_to", &srv, w_->call_timeout)) {
        ++answered;
        accepted += srv.response.success;
        EXPECT_TRUE(srv.response.success || !srv.response.message.empty())
            << "a refusal without a message";
      } else {
        ADD_FAILURE() << "push_to " << k << " not answered within " << w_->call_timeout << " s";
      }
    } else if (what < 9) {
      std_srvs::Trigger cancel;
      answered += call("cancel", &cancel, w_->call_timeout);
    } else {
      point_push::LoadTable srv;
      srv.request.path = paths[std::uniform_int_distribution<size_t>(0, std::size(paths) - 1)(rng)];
      if (call("load_table", &srv, w_->call_timeout)) {
        ++answered;
        EXPECT_TRUE(srv.response.success || !srv.response.message.empty())
            << "a refusal without a message";
      } else {
        ADD_FAILURE() << "load_table " << srv.request.path << " not answered within "
                      << w_->call_timeout << " s";
      }
    }
  }
  std::printf("[ MEASURED ] %d random requests: %d answered, %d push_to accepted\n", calls,
              answered, accepted);
  EXPECT_EQ(answered, calls);
  EXPECT_GT(accepted, 0) << "no valid goal in the stream: the seed tests refusals only";
  // The robot stands after a cancel, and the node still ticks (zeroAfter checks both).
  const ros::Time cancelled = ros::Time::now();
  std_srvs::Trigger cancel;
  ASSERT_TRUE(call("cancel", &cancel, w_->call_timeout)) << "node dead after the stream";
  EXPECT_FALSE(zeroAfter(cancelled).isZero()) << "cmd_vel not zero after the stream's cancel";
}

// Case 7 (checked on every command received, reported per case in TearDown): every cmd_vel of
// the whole run finite and within config/controller.yaml's limits, and those limits the node's.
TEST_F(ControllerSafetyTest, EveryCommandIsFiniteAndWithinTheLimits) {
  double max_linear = 0.0, max_angular = 0.0;
  ASSERT_TRUE(ros::param::get(w_->controller_ns + "/max_linear", max_linear));
  ASSERT_TRUE(ros::param::get(w_->controller_ns + "/max_angular", max_angular));
  EXPECT_EQ(max_linear, w_->max_linear) << "the .test file's limits are not the controller's";
  EXPECT_EQ(max_angular, w_->max_angular) << "the .test file's limits are not the controller's";
  // 20 Hz over the cases above (about 10 s): hundreds of commands.
  EXPECT_GT(w_->commandCount(), 100u);
  const auto v = w_->violations();
  EXPECT_TRUE(v.empty()) << v.size()
                         << " commands out of limits or not finite, the first: " << v.front();
}

}  // namespace

int main(int argc, char** argv) {
  testing::InitGoogleTest(&argc, argv);
  ros::init(argc, argv, "controller_safety_test");
  ros::NodeHandle keep_node_up;  // the node shuts down when its last NodeHandle goes
  ros::AsyncSpinner spinner(2);
  spinner.start();
  World world;
  g_world = &world;
  const int result = RUN_ALL_TESTS();
  g_world = nullptr;
  spinner.stop();
  return result;
}
