// Conversions between ROS messages and the core library's types, in one place (the nodes'
// callbacks are: convert -> core -> convert -> publish). Poses are (x [m], y [m], theta [rad])
// of the object's centre of mass; Eigen::Vector3d in the core, geometry_msgs/Pose2D here.
#pragma once

#include <geometry_msgs/Point.h>
#include <geometry_msgs/Pose2D.h>
#include <geometry_msgs/Quaternion.h>
#include <nav_msgs/Path.h>
#include <ros/time.h>
#include <visualization_msgs/MarkerArray.h>

#include <Eigen/Core>
#include <string>
#include <vector>

#include "point_push/PlanPush.h"
#include "point_push/mechanics/body.h"
#include "point_push/planning/push_planner.h"

namespace point_push {

Eigen::Vector3d toEigen(const geometry_msgs::Pose2D& pose);
geometry_msgs::Pose2D toPose2D(const Eigen::Vector3d& pose);

/// Rotation by `theta` [rad] about z (a planar heading as a 3-D orientation).
geometry_msgs::Quaternion yawToQuaternion(double theta);
/// The heading [rad] of an orientation: its rotation about z (roll and pitch ignored). A
/// quaternion of any non-zero norm is taken as the rotation it is a multiple of (messages
/// typed by hand are rarely unit); NaN for a zero or non-finite one, which has no rotation
/// (quaternionProblem() says why).
double quaternionToYaw(const geometry_msgs::Quaternion& q);
/// Why `q` is no orientation ("" if it is one): a non-finite component or a (near-)zero norm,
/// e.g. the all-zero quaternion of a message whose orientation was left out.
std::string quaternionProblem(const geometry_msgs::Quaternion& q);

/// The planner's query from a service request: a zero speed, segments or max_angle takes the
/// value of `defaults` (the node's parameters); everything else is passed on unchanged, so the
/// planner's own validation refuses negative and non-finite values with its message.
PlanRequest toPlanRequest(const PlanPush::Request& request, const PushTask& defaults);

/// A predicted path (t [s], x [m], y [m], theta [rad] per sample) as a nav_msgs/Path in
/// `frame_id`: one PoseStamped per sample, stamped `stamp` + t, orientation from theta.
nav_msgs::Path toPathMsg(const std::vector<Eigen::Vector4d>& samples, const std::string& frame_id,
                         const ros::Time& stamp);

/// Fills the response from the planner's result: success, message, angles, final time, path
/// (see toPathMsg), closest pose and terminal error. A refused request (kInvalidRequest) has no
/// pose to report: closest_pose is left zero and terminal_error empty.
void toResponse(const PlanResult& result, const std::string& frame_id, const ros::Time& stamp,
                PlanPush::Response* response);

/// The corners of the body's footprint at `pose`, closed (5 points: the first repeated), in the
/// world frame [m], z = 0.
std::vector<geometry_msgs::Point> footprintOutline(const Body& body, const Eigen::Vector3d& pose);

/// rviz markers of a plan in `frame_id`: namespace "path" (LINE_STRIP through the predicted
/// object centres), "start" and "goal" (LINE_STRIP outlines of the footprint at those poses).
visualization_msgs::MarkerArray toMarkers(const Body& body, const Eigen::Vector3d& start,
                                          const Eigen::Vector3d& goal,
                                          const std::vector<Eigen::Vector4d>& samples,
                                          const std::string& frame_id, const ros::Time& stamp);

}  // namespace point_push
