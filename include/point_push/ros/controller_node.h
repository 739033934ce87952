// The controller node (doc/design.md, "Interfaces"): pushes the tracked box to a goal with the
// feedback table (thesis ch. 4) through the core's PushSupervisor (control/push_supervisor.h):
// approach, contact, push, stop. Timer-driven (~rate, 40 Hz). Reads the box pose from the
// tracker (`box_pose`, `box_state`) and the robot pose through tf2 (~fixed_frame -> ~base_frame);
// publishes `cmd_vel` (geometry_msgs/Twist; zero whenever it is not moving, never NaN, never
// over the limits), `push_status` (point_push/PushStatus) and `~markers`. Services: `push_to`
// (point_push/PushTo), `cancel` (std_srvs/Trigger), `load_table` (point_push/LoadTable).
// Parameters: config/controller.yaml is their reference.
#pragma once

#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <ros/callback_queue.h>
#include <ros/node_handle.h>
#include <ros/publisher.h>
#include <ros/service_server.h>
#include <ros/spinner.h>
#include <ros/subscriber.h>
#include <ros/timer.h>
#include <ros/wall_timer.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <memory>
#include <mutex>
#include <string>

#include "point_push/BoxState.h"
#include "point_push/LoadTable.h"
#include "point_push/PushTo.h"
#include "point_push/control/feedback_table.h"
#include "point_push/control/push_supervisor.h"
#include "point_push/mechanics/body.h"

namespace point_push {

struct ControllerNodeParams {
  std::string table_file;  ///< ~table_file: the feedback table (point_push build-table); required
  std::string body_file;   ///< ~body_file: the body YAML the table was built for; required
  double rate = 40.0;      ///< ~rate [Hz] control ticks
  std::string fixed_frame = "odom";     ///< ~fixed_frame: of the box poses and goals
  std::string base_frame = "base_link"; ///< ~base_frame: the robot
  /// ~tick_timeout [s] wall time without a control tick (a dead /clock under use_sim_time, a
  /// stalled spinner) after which a watchdog publishes a zero cmd_vel and stops the push.
  double tick_timeout = 0.25;
  SupervisorParams supervisor;          ///< the rest (see config/controller.yaml)
  std::string validate() const;
};

/// Reads the private parameters (unknown names refused, types checked) and validates them.
std::string readParameters(const ros::NodeHandle& private_nh, ControllerNodeParams* params);

class ControllerNode {
 public:
  ControllerNode(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh);
  ~ControllerNode();
  /// Parameters, body and table (its compatibility checked); on a problem ROS_FATAL naming it,
  /// false (main exits 1).
  bool initialize();

 private:
  void tick(const ros::TimerEvent&);
  void boxPoseCallback(const geometry_msgs::PoseWithCovarianceStamped& msg);
  void boxStateCallback(const BoxState& msg);
  bool pushTo(PushTo::Request& request, PushTo::Response& response);
  bool cancel(std_srvs::Trigger::Request& request, std_srvs::Trigger::Response& response);
  bool loadTable(LoadTable::Request& request, LoadTable::Response& response);
  /// The supervisor's inputs now (robot pose from tf2: false if it is not available).
  bool inputs(SupervisorInput* in, std::string* error);
  /// Loads and checks a table file: "" or why it is refused. Touches no state the tick uses
  /// (only the body, which never changes), so it runs without the mutex.
  std::string openTable(const std::string& path, std::unique_ptr<FeedbackTable>* table) const;
  /// Wall-clock watchdog: no tick for ~tick_timeout while moving -> zero cmd_vel, push stopped.
  void watchdog(const ros::WallTimerEvent&);
  void publishZero();

  ros::NodeHandle nh_, private_nh_;
  ControllerNodeParams params_;
  std::unique_ptr<Body> body_;
  std::unique_ptr<FeedbackTable> table_;
  std::unique_ptr<PushSupervisor> supervisor_;
  tf2_ros::Buffer tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  ros::Subscriber box_pose_sub_, box_state_sub_;
  ros::Publisher cmd_pub_, status_pub_, marker_pub_;
  ros::ServiceServer push_service_, cancel_service_, table_service_;
  ros::Timer timer_;
  /// load_table and the watchdog each on a queue of their own, served by a thread of their own:
  /// reading and triangulating a table takes up to seconds and must not delay the tick, and
  /// the watchdog must fire when the main queue's timer does not.
  ros::CallbackQueue table_queue_, watchdog_queue_;
  std::unique_ptr<ros::AsyncSpinner> table_spinner_, watchdog_spinner_;
  ros::WallTimer watchdog_timer_;
  std::mutex load_mutex_;  ///< one load_table at a time
  std::mutex mutex_;  ///< callbacks and services vs the tick and the watchdog
  ros::WallTime last_tick_;   ///< wall time of the last tick (under mutex_)
  bool last_command_zero_ = true;  ///< the last cmd_vel published was zero (under mutex_)
  bool have_box_ = false, box_lost_ = false;
  Eigen::Vector3d box_ = Eigen::Vector3d::Zero();
  ros::Time box_stamp_;
  PushPhase logged_phase_ = PushPhase::IDLE;  ///< the last phase logged (ROS_INFO on a change)
};

}  // namespace point_push
