// The controller node (doc/design.md, "Interfaces"): pushes the tracked box to a goal with the
// feedback table (thesis ch. 4) through the core's PushSupervisor (control/push_supervisor.h):
// approach, contact, push, stop. Timer-driven (~rate, 40 Hz). Reads the box pose from the
// tracker (`box_pose`, `box_state`) and the robot pose through tf2 (~fixed_frame -> ~base_frame);
// publishes `cmd_vel` (geometry_msgs/Twist; zero whenever it is not moving, never NaN, never
// over the limits), `push_status` (point_push/PushStatus) and `~markers`. The goal interface is
// the actionlib server `push_box` (point_push/PushBoxAction: feedback, result, preempt, cancel)
// and ~goal_topic (a geometry_msgs/PoseStamped, rviz's "2D Nav Goal", sent to push_box). The
// services `push_to` (point_push/PushTo) and `cancel` (std_srvs/Trigger) are kept as thin
// wrappers (a push_to goal preempts an action goal, cancel ends it); `load_table`
// (point_push/LoadTable). Parameters: config/controller.yaml is their reference.
#pragma once

#include <actionlib/client/simple_action_client.h>
#include <actionlib/server/action_server.h>
#include <geometry_msgs/PoseStamped.h>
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

#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "point_push/BoxState.h"
#include "point_push/LoadTable.h"
#include "point_push/PushBoxAction.h"
#include "point_push/PushStatus.h"
#include "point_push/PushTo.h"
#include "point_push/control/feedback_table.h"
#include "point_push/control/law_factory.h"
#include "point_push/control/push_supervisor.h"
#include "point_push/mechanics/body.h"
#include "point_push/planning/push_planner.h"

namespace point_push {

struct ControllerNodeParams {
  std::string table_file;  ///< ~table_file: the feedback table (point_push build-table); required
  std::string body_file;   ///< ~body_file: the body YAML the table was built for; required
  /// ~map_file: a YAML whose `walls` (config/world.yaml's schema: the world file in simulation)
  /// the approach goes round; empty: open floor
  std::string map_file;
  double rate = 40.0;                    ///< ~rate [Hz] control ticks
  std::string fixed_frame = "odom";      ///< ~fixed_frame: of the box poses and goals
  std::string base_frame = "base_link";  ///< ~base_frame: the robot
  /// ~tick_timeout [s] wall time without a control tick (a dead /clock under use_sim_time, a
  /// stalled spinner) after which a watchdog publishes a zero cmd_vel and stops the push.
  double tick_timeout = 0.25;
  /// ~transform_timeout [s]: how long a push_box goal in another frame waits for its transform
  /// before it is rejected.
  double transform_timeout = 1.0;
  /// ~goal_topic: geometry_msgs/PoseStamped goals (rviz's "2D Nav Goal" tool set to this topic)
  /// sent to push_box, as move_base_simple/goal is to move_base.
  std::string goal_topic = "push_box_simple/goal";
  /// ~law: the pushing law (config/controller.yaml): "table" (the thesis's feedback table, within
  /// its domain), "replan" (Ipopt re-planning on a worker thread), "adaptive" (friction
  /// estimation, then re-planning).
  std::string law = "adaptive";
  double replan_period = 0.25;    ///< ~replan_period [s] between re-plans (replan, adaptive)
  double replan_deadline = 0.25;  ///< ~replan_deadline [s] wall-clock limit of one re-plan
  bool allow_loops = true;  ///< ~allow_loops: plan a loop when no direct approach reaches the goal
  /// ~loop_lead_in [m]: a loop comes round to the pose this far behind the goal (LawSettings')
  double loop_lead_in = LawSettings{}.loop_lead_in;
  /// ~contact_offset: the adaptive law plans with the contact where the tip is along the face
  /// (LawSettings')
  bool contact_offset = LawSettings{}.contact_offset;
  SupervisorParams supervisor;  ///< the rest (see config/controller.yaml)
  std::string validate() const;
};

/// Reads the private parameters (unknown names refused, types checked) and validates them.
std::string readParameters(const ros::NodeHandle& private_nh, ControllerNodeParams* params);

class ControllerNode {
 public:
  using PushBoxServer = actionlib::ActionServer<PushBoxAction>;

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
  /// push_box goals and cancels, on the action queue's thread (a goal may wait for tf there).
  void actionGoal(PushBoxServer::GoalHandle goal);
  void actionCancel(PushBoxServer::GoalHandle goal);
  /// ~goal_topic: sent to push_box through the node's own client.
  void simpleGoal(const geometry_msgs::PoseStamped& msg);
  /// A goal pose in ~fixed_frame: transformed (waiting up to `wait` for tf), or "" and *error.
  bool goalInFixedFrame(const geometry_msgs::PoseStamped& goal, ros::Duration wait,
                        Eigen::Vector3d* fixed, double* frame_yaw, std::string* error);
  /// Starts a push to `goal` (~fixed_frame); "" or why it is refused. Under mutex_.
  std::string startPush(const Eigen::Vector3d& goal);
  /// The result of the action goal in progress, now.
  PushBoxResult actionResult(bool reached, const std::string& message) const;
  enum class GoalEnd { SUCCEEDED, ABORTED, PREEMPTED };
  /// Ends the action goal in progress (if any) with `how`. Under mutex_.
  void endActionGoal(GoalEnd how, const std::string& message);
  /// Per tick while an action goal runs: path length, feedback (at most ~10 Hz), the end.
  void serveActionGoal(const SupervisorOutput& out, const PushStatus& status);
  /// The supervisor's inputs now (robot pose from tf2: false if it is not available).
  bool inputs(SupervisorInput* in, std::string* error);
  /// Loads and checks a table file: "" or why it is refused. Touches no state the tick uses
  /// (only the body, which never changes), so it runs without the mutex.
  std::string openTable(const std::string& path, std::unique_ptr<FeedbackTable>* table) const;
  /// The supervisor's law factory for ~law over `table` (null for "table": the thesis's
  /// controller).
  PushLawFactory lawFactory(const FeedbackTable& table) const;
  /// Logs the control timer's period over the push that just ended (p50, p99, max): a solve on
  /// the worker thread must not stretch it.
  void logTickPeriods();
  /// Wall-clock watchdog: no tick for ~tick_timeout while moving -> zero cmd_vel, push stopped.
  void watchdog(const ros::WallTimerEvent&);
  void publishZero();

  ros::NodeHandle nh_, private_nh_;
  ControllerNodeParams params_;
  std::unique_ptr<Body> body_;
  std::unique_ptr<FeedbackTable> table_;
  std::unique_ptr<PushPlanner> replanner_;  ///< the re-planning laws' (nominal body, 30 s plans)
  std::unique_ptr<PushSupervisor> supervisor_;
  tf2_ros::Buffer tf_buffer_;
  std::unique_ptr<tf2_ros::TransformListener> tf_listener_;
  ros::Subscriber box_pose_sub_, box_state_sub_;
  ros::Publisher cmd_pub_, status_pub_, marker_pub_;
  ros::ServiceServer push_service_, cancel_service_, table_service_;
  ros::Subscriber simple_goal_sub_;
  /// push_box on a queue and thread of its own: a goal in another frame waits for its transform
  /// there, not in the tick's queue.
  ros::CallbackQueue action_queue_;
  std::unique_ptr<ros::AsyncSpinner> action_spinner_;
  std::unique_ptr<PushBoxServer> action_server_;
  std::unique_ptr<actionlib::SimpleActionClient<PushBoxAction>> simple_goal_client_;
  /// The action goal being pushed (under mutex_): its handle, the yaw of its frame in
  /// ~fixed_frame (final_error is reported in the goal's frame), when it started, the box's path.
  struct ActionGoal {
    PushBoxServer::GoalHandle handle;
    Eigen::Vector3d goal;  ///< in ~fixed_frame
    double frame_yaw = 0.0;
    ros::Time start;
    double path_length = 0.0;
    Eigen::Vector3d last_box = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
    ros::Time last_feedback;
    ros::Time stopped_at;  ///< DONE: when the base had braked to a stop
  };
  std::optional<ActionGoal> action_goal_;
  ros::Timer timer_;
  /// load_table and the watchdog each on a queue of their own, served by a thread of their own:
  /// reading and triangulating a table takes up to seconds and must not delay the tick, and
  /// the watchdog must fire when the main queue's timer does not.
  ros::CallbackQueue table_queue_, watchdog_queue_;
  std::unique_ptr<ros::AsyncSpinner> table_spinner_, watchdog_spinner_;
  ros::WallTimer watchdog_timer_;
  std::mutex load_mutex_;    ///< one load_table at a time
  std::mutex mutex_;         ///< callbacks and services vs the tick and the watchdog
  ros::WallTime last_tick_;  ///< wall time of the last tick (under mutex_)
  std::vector<double>
      tick_periods_;               ///< [s] wall time between ticks during the push (under mutex_)
  bool last_command_zero_ = true;  ///< the last cmd_vel published was zero (under mutex_)
  bool have_box_ = false, box_lost_ = false;
  Eigen::Vector3d box_ = Eigen::Vector3d::Zero();
  ros::Time box_stamp_;
  PushPhase logged_phase_ = PushPhase::IDLE;  ///< the last phase logged (ROS_INFO on a change)
};

}  // namespace point_push
