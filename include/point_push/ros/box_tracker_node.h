// The box tracker node (doc/design.md, "Interfaces"; thesis Sec. 2.6): the core's BoxTracker
// (perception/box_tracker.h) on every sensor_msgs/LaserScan of `scan`, its estimate moved from
// the scan's frame into ~fixed_frame through tf2 and published on `box_pose`
// (geometry_msgs/PoseWithCovarianceStamped, while TRACKING), `box_state` (point_push/BoxState,
// every accepted scan: in the scan's own frame when tf cannot place it in ~fixed_frame) and
// `~markers` (visualization_msgs/MarkerArray) for rviz. Every output keeps the scan's stamp.
// Parameters: config/tracker.yaml is their reference.
#pragma once

#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <ros/node_handle.h>
#include <ros/publisher.h>
#include <ros/subscriber.h>
#include <sensor_msgs/LaserScan.h>
#include <tf2/LinearMath/Transform.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>
#include <visualization_msgs/MarkerArray.h>

#include <Eigen/Core>
#include <optional>
#include <string>

#include "point_push/BoxState.h"
#include "point_push/perception/box_tracker.h"

namespace point_push {

/// The node's private parameters. The tracker's own (~length ... ~initial_angular_speed_sigma,
/// by their BoxTrackerParams names) default in box_tracker.h, so that they are written in exactly
/// one place in the code.
struct BoxTrackerNodeParams {
  BoxTrackerParams tracker;
  /// ~fixed_frame: frame of every output (REP 105: odom, or map), not starting with '/'.
  std::string fixed_frame = "odom";
  /// ~transform_timeout [s]: how long a scan's callback waits for the fixed_frame <- laser
  /// transform at the scan's stamp. The callback blocks meanwhile, so this is kept well below the
  /// scan period (25 ms at 40 Hz) times the subscriber queue; >= 0.
  double transform_timeout = 0.05;
  /// ~frame_velocity_interval [s]: the laser frame's own motion in fixed_frame is the difference
  /// of the transforms at the stamp and this much earlier (see toFixedFrame); > 0.
  double frame_velocity_interval = 0.05;
  /// ~marker_lifetime [s]: rviz drops a marker not refreshed for this long, so a box is not left
  /// drawn when the scans stop; 0 = forever (rviz's convention), else >= 0.
  double marker_lifetime = 0.5;

  /// Empty when every parameter is valid, else "<name>: <what is wrong>" for the first bad one
  /// (name without the "~"; the tracker's own through BoxTrackerParams::validate()).
  std::string validate() const;
};

/// Reads the parameters under `private_nh` into `params` (fields not set keep their values), with
/// their types checked and unknown names refused (see parameters.h), then validates them.
/// Returns "" or "<name>: <what is wrong>".
std::string readParameters(const ros::NodeHandle& private_nh, BoxTrackerNodeParams* params);

/// The tracker's planar estimate in the fixed frame.
struct FixedFrameEstimate {
  /// x [m], y [m], theta [rad]: the core's (unwrapped) theta plus the laser's yaw, so it stays
  /// continuous while the laser does not turn through +-pi in the fixed frame.
  Eigen::Vector3d pose = Eigen::Vector3d::Zero();
  /// d/dt of pose in the fixed frame [m/s, m/s, rad/s]: the box's velocity relative to the
  /// laser, rotated, plus the laser frame's own motion (a box standing still in the fixed frame
  /// has zero velocity even when the robot carrying the laser moves).
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();  ///< of pose [m^2, m rad, rad^2]
};

/// `estimate` (which must have a pose) from the laser frame into the fixed frame.
/// `fixed_from_laser` is the transform at the scan's stamp, `fixed_from_laser_before` the one
/// `interval` [s] earlier. The scan plane is taken as parallel to the fixed frame's xy plane
/// (laser upright, or upside down: then its theta counts the other way): the pose is the full 3-D
/// transform of (x, y, 0, theta) projected on xy; covariance and the relative velocity go through
/// that map's Jacobian. The laser's own motion is a backward difference over `interval`: exact
/// for a laser translating at constant velocity, off by interval/2 times its acceleration (for a
/// laser turning at w, w^2 r/2 at a box r from its axis) otherwise.
FixedFrameEstimate toFixedFrame(const TrackEstimate& estimate,
                                const tf2::Transform& fixed_from_laser,
                                const tf2::Transform& fixed_from_laser_before, double interval);

/// [m^2, rad^2] variance put on z, roll and pitch of `box_pose`: the tracker does not estimate
/// them (the box stands on the plane z = 0), and a large value is how a PoseWithCovariance says
/// "unknown" to consumers such as robot_localization (0 would claim they are exact).
constexpr double kUnestimatedVariance = 1e6;

/// box_pose: the pose (z = 0, orientation the yaw theta), covariance rows/columns x, y, yaw from
/// `fixed.covariance`, kUnestimatedVariance on the diagonal for z, roll, pitch, zero elsewhere.
geometry_msgs::PoseWithCovarianceStamped toPoseMsg(const FixedFrameEstimate& fixed,
                                                   const std::string& frame_id,
                                                   const ros::Time& stamp);

/// box_state: status, matched, faces, residual from `estimate`; pose, velocity and covariance
/// from `fixed`, or all zero when there is none (status SEARCHING or LOST: no pose to report).
BoxState toBoxStateMsg(const TrackEstimate& estimate, const FixedFrameEstimate* fixed,
                       const std::string& frame_id, const ros::Time& stamp);

/// ~markers of a box at `fixed.pose` (length along theta, width across) in `frame_id`: namespace
/// "footprint" (LINE_STRIP outline at z = 0), "heading" (ARROW from the centre along theta) and
/// "status" (TEXT_VIEW_FACING: the status and faces). Green: TRACKING and matched in this scan;
/// yellow: TRACKING on the prediction only (an occlusion); red: LOST (the last pose, stale).
visualization_msgs::MarkerArray toTrackMarkers(const FixedFrameEstimate& fixed, TrackStatus status,
                                               bool matched, int faces, const BoxTrackerParams& box,
                                               const std::string& frame_id, const ros::Time& stamp,
                                               double lifetime);

/// One DELETEALL marker: clears the box from rviz when there is no track.
visualization_msgs::MarkerArray deleteTrackMarkers(const std::string& frame_id,
                                                   const ros::Time& stamp);

class BoxTrackerNode {
 public:
  /// `nh` resolves the relative topic names (scan, box_pose, box_state), `private_nh` the
  /// ~parameters and ~markers.
  BoxTrackerNode(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh);

  /// Reads and validates the parameters, then advertises and subscribes. On a bad parameter:
  /// logs ROS_FATAL naming it, advertises nothing and returns false (main exits 1).
  bool initialize();

  /// What the node did with the scans so far, one line for the log at shutdown (a replayed bag's
  /// end): scans, refused, with a pose, tracked without a transform, SEARCHING, LOST.
  std::string summary() const;

 private:
  /// scanFromMessage -> BoxTracker::update -> tf2 -> convert -> publish. A refused scan (the core's
  /// validate()) publishes nothing (ROS_WARN_THROTTLE says why). Every other scan gets a
  /// box_state; while TRACKING also box_pose and ~markers, when the transform to fixed_frame is
  /// available at the scan's stamp — when it is not, box_state alone, in the scan's frame
  /// (header.frame_id), with a throttled warning. ~markers while there is a box to show (and one
  /// deletion when it goes).
  void scanCallback(const sensor_msgs::LaserScan::ConstPtr& msg);

  /// fixed_frame <- `frame` at `stamp` and frame_velocity_interval earlier; false (and a
  /// throttled warning) when either is not available within transform_timeout.
  bool lookUp(const std::string& frame, const ros::Time& stamp, tf2::Transform* now,
              tf2::Transform* before);

  ros::NodeHandle nh_;
  ros::NodeHandle private_nh_;
  BoxTrackerNodeParams params_;
  std::optional<BoxTracker> tracker_;  ///< set by initialize() (needs the parameters)
  tf2_ros::Buffer tf_buffer_;
  std::optional<tf2_ros::TransformListener> tf_listener_;  ///< started by initialize()
  ros::Subscriber scan_sub_;
  ros::Publisher pose_pub_;
  ros::Publisher state_pub_;
  ros::Publisher marker_pub_;
  /// The last box shown in rviz (drawn red when the track is LOST); empty when none is shown.
  std::optional<FixedFrameEstimate> shown_;
  /// The laser in the fixed frame at the last swept scan's stamp (Scan::sensor_motion).
  std::optional<tf2::Transform> last_laser_;
  struct Counts {
    long scans = 0, refused = 0, poses = 0, untransformed = 0, searching = 0, lost = 0;
  } counts_;  ///< for summary()
};

}  // namespace point_push
