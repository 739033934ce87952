// The sim node: the simulated world (sim/world.h, MuJoCo) on ROS. Publishes /clock (run the other
// nodes with use_sim_time), `scan` (sensor_msgs/LaserScan, frame ~laser_frame, at the scanner's
// rate), `odom` (nav_msgs/Odometry) and the tf odom -> base_link -> pusher_tip (at ~odom_rate), the
// static tf base_link -> laser, the true box pose on `ground_truth/box_pose`
// (geometry_msgs/PoseStamped, at ~odom_rate and at every scan's stamp) and rviz markers on
// `~markers` (robot, true box, walls); subscribes `cmd_vel` (geometry_msgs/Twist). Runs headless at
// ~rate_factor times real time (0: as fast as it can). Parameters: config/sim.yaml is their
// reference.
#pragma once

#include <geometry_msgs/Twist.h>
#include <ros/node_handle.h>
#include <ros/publisher.h>
#include <ros/subscriber.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>

#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "point_push/mechanics/body.h"
#include "point_push/mechanics/friction_disturbance.h"
#include "point_push/sim/world.h"

namespace point_push {

struct SimNodeParams {
  std::string world_file;  ///< ~world_file: the world YAML (config/world.yaml); required
  std::string body_file;   ///< ~body_file: the body YAML (config/box.yaml); required
  /// ~world_body_file: the body the world simulates, if not body_file's (the controller's): a box
  /// whose friction or centre of mass the controller does not know, with the same footprint and
  /// contact about the footprint's centre (EpisodeSpec::world_body). Empty: body_file's.
  std::string world_body_file;
  double rate_factor = 1.0;   ///< ~rate_factor: simulated seconds per wall second; 0 = unpaced
  double odom_rate = 50.0;    ///< ~odom_rate [Hz] odom, tf and ground truth
  double clock_rate = 200.0;  ///< ~clock_rate [Hz] /clock (and how often cmd_vel is read)
  double cmd_vel_timeout =
      0.5;  ///< ~cmd_vel_timeout [s] no command for this long: stop (as a Kobuki does)
  /// ~wait_for_subscribers: before t = 0, wait (up to 30 s of wall time) until `scan` has a
  /// subscriber (rosbag record: the bag then starts at t = 0).
  bool wait_for_subscribers = false;
  double duration = 0.0;  ///< ~duration [s] of simulated time, then the node exits; 0 = forever
  /// ~script: [[duration s, v m/s, omega rad/s], ...] driven from t = 0 instead of cmd_vel (for
  /// recording bags); cmd_vel takes over when it ends.
  std::vector<Eigen::Vector3d> script;
  /// ~friction_disturbance: [[support, scale, t_start s, t_end s], ...]: support i's floor friction
  /// multiplied by scale between the (simulated) times (thesis Sec. 4.3's disturbances).
  std::vector<FrictionDisturbance> disturbances;
  /// ~box_knocks: [[after s, dx m, dy m, turn rad], ...]: the box moved by (dx, dy) in its frame
  /// and turned, once the pushing tip has touched it for `after` s since the previous knock
  /// (sim/world.h's BoxKnock: a box knocked aside mid-push).
  std::vector<BoxKnock> knocks;
  /// ~episode_seed (>= 0), ~episode: the campaign's episode (campaign/campaign.h, drawEpisode: the
  /// same as `point_push campaign --seed S` draws for index `episode`): the box's and the robot's
  /// starts, the hidden body (mass, each support's mu) and the friction disturbance, timed from the
  /// tip's first touch of the box (the campaign's, from the push's first tick); these replace
  /// robot_start, box_start and friction_disturbance. The world file should be the campaign's room
  /// (config/campaign_world.yaml). -1: off.
  int episode_seed = -1;
  int episode = 0;
  /// ~robot_start, ~box_start: [x, y, theta] overriding the world file's (launch arguments).
  std::optional<Eigen::Vector3d> robot_start, box_start;
  std::string odom_frame = "odom";       ///< ~odom_frame
  std::string base_frame = "base_link";  ///< ~base_frame
  std::string laser_frame = "laser";     ///< ~laser_frame
  /// ~tip_frame: the pushing tip's centre as a tf frame under base_frame (at ~odom_rate), where
  /// its spring mount holds it: what a tip sensor would give (identify --bag --tip-frame).
  std::string tip_frame = "pusher_tip";
  /// "" or "<name>: <what is wrong>" (files are not opened here).
  std::string validate() const;
};

/// Reads the private parameters (unknown names refused, types checked) and validates them.
std::string readParameters(const ros::NodeHandle& private_nh, SimNodeParams* params);

class SimNode {
 public:
  SimNode(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh);
  /// Parameters, body and world; on a problem logs ROS_FATAL naming it and returns false.
  bool initialize();
  /// Steps the world until ros::ok() is false or ~duration is reached.
  void run();

 private:
  void commandCallback(const geometry_msgs::Twist& msg);
  void publishState(const ros::Time& stamp);
  void publishScan(const ros::Time& stamp);
  void publishMarkers(const ros::Time& stamp);

  ros::NodeHandle nh_, private_nh_;
  SimNodeParams params_;
  std::unique_ptr<Body> body_;
  std::unique_ptr<World> world_;
  std::unique_ptr<KnockScript> knock_script_;
  std::unique_ptr<Body> world_body_;  ///< the episode's hidden body (episode mode)
  std::vector<FrictionDisturbance> touch_disturbances_;  ///< timed from the first touch
  double first_touch_ = -1.0;  ///< [s] world time of the tip's first touch
  ros::Publisher clock_pub_, scan_pub_, odom_pub_, truth_pub_, marker_pub_, bumper_pub_;
  std::uint64_t bumper_steps_ = 0;  ///< world steps with the robot's body touching the box
  ros::Subscriber cmd_sub_;
  tf2_ros::TransformBroadcaster tf_;
  tf2_ros::StaticTransformBroadcaster static_tf_;
  double last_command_ = -1e9;  ///< [s] sim time of the last cmd_vel
  bool have_command_ = false;
};

}  // namespace point_push
