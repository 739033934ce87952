// The static_frames node: fixed transforms (a sensor's mount on the robot) published once, latched,
// on /tf_static through tf2_ros::StaticTransformBroadcaster — the job of tf2_ros's
// static_transform_publisher, which Debian does not package. The sim node publishes its own laser
// mount the same way, from the world file; this node is for a real robot (launch/robot.launch).
// Parameter: ~transforms, a list of {parent, child, pose: [x, y, z, yaw, pitch, roll]} (the
// child frame's pose in the parent frame, in static_transform_publisher's order: metres, then
// radians about z, y, x), all checked at start-up.
#pragma once

#include <geometry_msgs/TransformStamped.h>
#include <ros/node_handle.h>
#include <ros/time.h>
#include <tf2_ros/static_transform_broadcaster.h>

#include <string>
#include <vector>

namespace point_push {

/// One fixed transform parent -> child.
struct StaticFrame {
  std::string parent;                ///< tf2 frame id, not starting with '/'
  std::string child;                 ///< tf2 frame id, not starting with '/', not the parent
  double x = 0.0, y = 0.0, z = 0.0;  ///< [m] the child's origin in the parent frame
  double yaw = 0.0, pitch = 0.0, roll = 0.0;  ///< [rad] about z, then y, then x (R = Rz Ry Rx)
};

struct StaticFramesParams {
  /// ~transforms: at least one. A child may appear once (a tf frame has one parent), and the
  /// transforms may not form a cycle.
  std::vector<StaticFrame> transforms;
  /// "" or "transforms[i].<field>: <what is wrong>" for the first bad one.
  std::string validate() const;
};

/// Reads ~transforms (every entry a struct with exactly parent, child and pose; nothing else under
/// the private namespace), then validates. Returns "" or "<name>: <what is wrong>".
std::string readParameters(const ros::NodeHandle& private_nh, StaticFramesParams* params);

/// The transform message of `frame`, stamped `stamp`; the rotation is tf2's setRPY(roll, pitch,
/// yaw), as static_transform_publisher's.
geometry_msgs::TransformStamped toTransformMsg(const StaticFrame& frame, const ros::Time& stamp);

class StaticFramesNode {
 public:
  explicit StaticFramesNode(const ros::NodeHandle& private_nh);
  /// Reads and validates the parameters and publishes every transform (latched: late subscribers
  /// get them too). On a bad parameter: ROS_FATAL naming it, nothing published, false (main
  /// exits 1).
  bool initialize();

 private:
  ros::NodeHandle private_nh_;
  StaticFramesParams params_;
  tf2_ros::StaticTransformBroadcaster broadcaster_;
};

}  // namespace point_push
