#include "point_push/ros/box_tracker_node.h"

#include <geometry_msgs/TransformStamped.h>
#include <ros/console.h>
#include <tf2/LinearMath/Matrix3x3.h>
#include <tf2/LinearMath/Quaternion.h>
#include <tf2/exceptions.h>
#include <xmlrpcpp/XmlRpcValue.h>

#include <array>
#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>
#include <utility>
#include <vector>

#include "point_push/ros/conversions.h"
#include "point_push/ros/parameters.h"

namespace point_push {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Scans waiting for the callback. The core takes about a millisecond per scan, so at 40 Hz the
// queue only fills while a callback waits for tf (transform_timeout); 10 scans (0.25 s) ride
// that out without dropping the scans that decide LOST (lost_timeout 0.3 s).
constexpr uint32_t kScanQueueSize = 10;

std::string got(double value) {
  std::ostringstream s;
  s << " (got " << value << ")";
  return s.str();
}

tf2::Transform toTransform(const geometry_msgs::TransformStamped& msg) {
  const auto& t = msg.transform;
  return tf2::Transform(tf2::Quaternion(t.rotation.x, t.rotation.y, t.rotation.z, t.rotation.w),
                        tf2::Vector3(t.translation.x, t.translation.y, t.translation.z));
}

// (-pi, pi]
double wrap(double angle) { return std::remainder(angle, 2.0 * kPi); }

// Yaw of the laser's x axis in the fixed frame, and +1 for an upright laser (its z axis up), -1
// for one upside down (its theta then counts clockwise seen from above).
double laserYaw(const tf2::Transform& t) {
  const tf2::Matrix3x3& r = t.getBasis();
  return std::atan2(r[1][0], r[0][0]);
}
double handedness(const tf2::Transform& t) { return t.getBasis()[2][2] >= 0.0 ? 1.0 : -1.0; }

// The box centre (x, y) in the fixed frame.
Eigen::Vector2d centre(const tf2::Transform& t, const Eigen::Vector3d& pose) {
  const tf2::Vector3 p = t * tf2::Vector3(pose.x(), pose.y(), 0.0);
  return {p.x(), p.y()};
}

geometry_msgs::Point point(const Eigen::Vector2d& p, double z = 0.0) {
  geometry_msgs::Point q;
  q.x = p.x();
  q.y = p.y();
  q.z = z;
  return q;
}

}  // namespace

std::string BoxTrackerNodeParams::validate() const {
  const std::string tracker_error = tracker.validate();
  if (!tracker_error.empty()) return tracker_error;  // "<name> = <value>: <why>"
  if (fixed_frame.empty()) return "fixed_frame: must not be empty";
  if (fixed_frame.front() == '/')
    return "fixed_frame: must not start with '/' (tf2 frame ids do not)";
  if (!std::isfinite(transform_timeout) || transform_timeout < 0.0)
    return "transform_timeout: must be finite and >= 0 [s]" + got(transform_timeout);
  if (!std::isfinite(frame_velocity_interval) || frame_velocity_interval <= 0.0)
    return "frame_velocity_interval: must be finite and > 0 [s]" + got(frame_velocity_interval);
  if (!std::isfinite(marker_lifetime) || marker_lifetime < 0.0)
    return "marker_lifetime: must be finite and >= 0 [s] (0: forever)" + got(marker_lifetime);
  return "";
}

std::string readParameters(const ros::NodeHandle& private_nh, BoxTrackerNodeParams* params) {
  BoxTrackerParams& t = params->tracker;
  // Each parameter once: its name (the tracker's are its BoxTrackerParams field names) and where
  // it goes.
  const std::string error =
      readFields(privateParameters(private_nh),
                 {field("length", &t.length),
                  field("width", &t.width),
                  field("length_tolerance", &t.length_tolerance),
                  field("width_tolerance", &t.width_tolerance),
                  field("corner_radius", &t.corner_radius),
                  field("min_return_fraction", &t.min_return_fraction),
                  field("side_tolerance", &t.side_tolerance),
                  field("corner_angle_tolerance", &t.corner_angle_tolerance),
                  field("outline_tolerance", &t.outline_tolerance),
                  field("max_fit_rms", &t.max_fit_rms),
                  field("breakpoint_lambda", &t.breakpoint_lambda),
                  field("range_sigma", &t.range_sigma),
                  field("split_distance", &t.split_distance),
                  field("search_x_min", &t.search_x_min),
                  field("search_x_max", &t.search_x_max),
                  field("search_y_min", &t.search_y_min),
                  field("search_y_max", &t.search_y_max),
                  field("gate_distance", &t.gate_distance),
                  field("gate_angle", &t.gate_angle),
                  field("lost_timeout", &t.lost_timeout),
                  field("accel_sigma", &t.accel_sigma),
                  field("angular_accel_sigma", &t.angular_accel_sigma),
                  field("measurement_sigma_xy", &t.measurement_sigma_xy),
                  field("measurement_sigma_theta", &t.measurement_sigma_theta),
                  field("heading_huber", &t.heading_huber),
                  field("initial_speed_sigma", &t.initial_speed_sigma),
                  field("initial_angular_speed_sigma", &t.initial_angular_speed_sigma),
                  field("transform_timeout", &params->transform_timeout),
                  field("frame_velocity_interval", &params->frame_velocity_interval),
                  field("marker_lifetime", &params->marker_lifetime),
                  field("min_segment_points", &t.min_segment_points),
                  field("confirm_detections", &t.confirm_detections),
                  field("fixed_frame", &params->fixed_frame)});
  if (!error.empty()) return error;
  return params->validate();
}

FixedFrameEstimate toFixedFrame(const TrackEstimate& estimate,
                                const tf2::Transform& fixed_from_laser,
                                const tf2::Transform& fixed_from_laser_before, double interval) {
  const double s = handedness(fixed_from_laser);
  const double yaw = laserYaw(fixed_from_laser);
  // Jacobian of (x, y, theta) in the fixed frame w.r.t. (x, y, theta) in the laser's.
  const tf2::Matrix3x3& r = fixed_from_laser.getBasis();
  Eigen::Matrix3d j;
  j << r[0][0], r[0][1], 0.0, r[1][0], r[1][1], 0.0, 0.0, 0.0, s;

  FixedFrameEstimate f;
  f.pose.head<2>() = centre(fixed_from_laser, estimate.pose);
  f.pose.z() = yaw + s * estimate.pose.z();
  f.covariance = j * estimate.covariance * j.transpose();
  // d/dt (T(t) p(t)) = T(t) dp/dt + dT/dt p: the relative velocity through the Jacobian plus the
  // motion the laser frame gives the point p where the box is now.
  f.velocity = j * estimate.velocity;
  f.velocity.head<2>() +=
      (f.pose.head<2>() - centre(fixed_from_laser_before, estimate.pose)) / interval;
  f.velocity.z() += wrap(yaw - laserYaw(fixed_from_laser_before)) / interval;
  return f;
}

geometry_msgs::PoseWithCovarianceStamped toPoseMsg(const FixedFrameEstimate& fixed,
                                                   const std::string& frame_id,
                                                   const ros::Time& stamp) {
  geometry_msgs::PoseWithCovarianceStamped msg;
  msg.header.stamp = stamp;
  msg.header.frame_id = frame_id;
  msg.pose.pose.position = point(fixed.pose.head<2>());
  msg.pose.pose.orientation = yawToQuaternion(fixed.pose.z());
  // 6 x 6 row-major over (x, y, z, roll, pitch, yaw): our (x, y, theta) are indices 0, 1, 5.
  const int index[3] = {0, 1, 5};
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k)
      msg.pose.covariance[6 * index[i] + index[k]] = fixed.covariance(i, k);
  for (int i : {2, 3, 4}) msg.pose.covariance[6 * i + i] = kUnestimatedVariance;
  return msg;
}

BoxState toBoxStateMsg(const TrackEstimate& estimate, const FixedFrameEstimate* fixed,
                       const std::string& frame_id, const ros::Time& stamp) {
  BoxState msg;
  msg.header.stamp = stamp;
  msg.header.frame_id = frame_id;
  switch (estimate.status) {
    case TrackStatus::SEARCHING:
      msg.status = BoxState::SEARCHING;
      break;
    case TrackStatus::TRACKING:
      msg.status = BoxState::TRACKING;
      break;
    case TrackStatus::LOST:
      msg.status = BoxState::LOST;
      break;
  }
  if (fixed != nullptr) {
    msg.pose = toPose2D(fixed->pose);
    msg.velocity = toPose2D(fixed->velocity);
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k) msg.covariance[3 * i + k] = fixed->covariance(i, k);
  }  // else: the message's zero pose, velocity and covariance (documented in the header)
  msg.matched = estimate.matched;
  msg.faces = static_cast<uint8_t>(estimate.faces);
  msg.residual = estimate.residual;
  return msg;
}

visualization_msgs::MarkerArray toTrackMarkers(const FixedFrameEstimate& fixed, TrackStatus status,
                                               bool matched, int faces, const BoxTrackerParams& box,
                                               const std::string& frame_id, const ros::Time& stamp,
                                               double lifetime) {
  std::array<float, 3> rgb{1.0f, 0.0f, 0.0f};  // LOST
  if (status == TrackStatus::TRACKING)
    rgb = matched ? std::array<float, 3>{0.0f, 0.8f, 0.0f} : std::array<float, 3>{1.0f, 0.8f, 0.0f};
  visualization_msgs::Marker base;
  base.header.frame_id = frame_id;
  base.header.stamp = stamp;
  base.action = visualization_msgs::Marker::ADD;
  base.pose.orientation.w = 1.0;
  base.color.r = rgb[0];
  base.color.g = rgb[1];
  base.color.b = rgb[2];
  base.color.a = 1.0f;
  base.lifetime = ros::Duration(lifetime);

  const Eigen::Vector2d c = fixed.pose.head<2>();
  const Eigen::Vector2d d(std::cos(fixed.pose.z()), std::sin(fixed.pose.z()));
  const Eigen::Vector2d n(-d.y(), d.x());
  const double a = 0.5 * box.length, b = 0.5 * box.width;

  visualization_msgs::MarkerArray markers;
  visualization_msgs::Marker outline = base;
  outline.ns = "footprint";
  outline.type = visualization_msgs::Marker::LINE_STRIP;
  outline.scale.x = 0.01;  // [m] line width
  for (const auto& [u, v] : {std::pair{a, b}, {-a, b}, {-a, -b}, {a, -b}, {a, b}})
    outline.points.push_back(point(c + u * d + v * n));
  markers.markers.push_back(outline);

  visualization_msgs::Marker arrow = base;
  arrow.ns = "heading";
  arrow.type = visualization_msgs::Marker::ARROW;
  arrow.scale.x = 0.01;  // [m] shaft diameter
  arrow.scale.y = 0.02;  // [m] head diameter
  arrow.scale.z = 0.03;  // [m] head length
  arrow.points = {point(c), point(c + a * d)};
  markers.markers.push_back(arrow);

  visualization_msgs::Marker text = base;
  text.ns = "status";
  text.type = visualization_msgs::Marker::TEXT_VIEW_FACING;
  text.scale.z = 0.08;  // [m] letter height
  text.pose.position = point(c, 0.2);
  text.text = std::string(toString(status)) +
              (status == TrackStatus::TRACKING
                   ? (matched ? " (" + std::to_string(faces) + (faces == 1 ? " face)" : " faces)")
                              : " (predicted)")
                   : "");
  markers.markers.push_back(text);
  return markers;
}

visualization_msgs::MarkerArray deleteTrackMarkers(const std::string& frame_id,
                                                   const ros::Time& stamp) {
  visualization_msgs::Marker m;
  m.header.frame_id = frame_id;
  m.header.stamp = stamp;
  m.action = visualization_msgs::Marker::DELETEALL;
  visualization_msgs::MarkerArray markers;
  markers.markers.push_back(m);
  return markers;
}

BoxTrackerNode::BoxTrackerNode(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh)
    : nh_(nh), private_nh_(private_nh) {}

bool BoxTrackerNode::initialize() {
  const std::string error = readParameters(private_nh_, &params_);
  if (!error.empty()) {
    ROS_FATAL_STREAM("bad parameter " << private_nh_.getNamespace() << "/" << error);
    return false;
  }
  tracker_.emplace(params_.tracker);  // cannot throw: the parameters were validated above
  // Its own spinner thread fills the buffer while a scan callback waits in lookupTransform.
  tf_listener_.emplace(tf_buffer_, nh_);

  pose_pub_ = nh_.advertise<geometry_msgs::PoseWithCovarianceStamped>("box_pose", 10);
  state_pub_ = nh_.advertise<BoxState>("box_state", 10);
  marker_pub_ = private_nh_.advertise<visualization_msgs::MarkerArray>("markers", 10);
  scan_sub_ = nh_.subscribe("scan", kScanQueueSize, &BoxTrackerNode::scanCallback, this);
  ROS_INFO_STREAM("tracking a " << params_.tracker.length << " m x " << params_.tracker.width
                                << " m box on " << scan_sub_.getTopic() << " in frame "
                                << params_.fixed_frame);
  return true;
}

bool BoxTrackerNode::lookUp(const std::string& frame, const ros::Time& stamp, tf2::Transform* now,
                            tf2::Transform* before) {
  const ros::Duration interval(params_.frame_velocity_interval);
  if (stamp.toSec() < interval.toSec()) {  // ros::Time cannot go below 0
    ROS_WARN_STREAM_THROTTLE(1.0, "scan stamped " << stamp << ": earlier than "
                                                  << "frame_velocity_interval after time 0, "
                                                     "no pose published");
    return false;
  }
  try {
    const ros::Duration timeout(params_.transform_timeout);
    *now = toTransform(tf_buffer_.lookupTransform(params_.fixed_frame, frame, stamp, timeout));
    *before = toTransform(
        tf_buffer_.lookupTransform(params_.fixed_frame, frame, stamp - interval, timeout));
  } catch (const tf2::TransformException& e) {
    ROS_WARN_STREAM_THROTTLE(1.0, "no transform " << params_.fixed_frame << " <- '" << frame
                                                  << "' at the scan's stamp " << stamp
                                                  << ", no pose published: " << e.what());
    return false;
  } catch (const std::runtime_error& e) {
    // ros::Time arithmetic on a stamp that is no time (unnormalised nanoseconds at the end of
    // its range: "Time is out of dual 32-bit range"): the scan cannot be placed, the node goes on.
    ROS_WARN_STREAM_THROTTLE(
        1.0, "scan stamp " << stamp.sec << " s " << stamp.nsec
                           << " ns cannot be looked up in tf, no pose published: " << e.what());
    return false;
  }
  return true;
}

std::string BoxTrackerNode::summary() const {
  std::ostringstream s;
  s << "box_tracker: " << counts_.scans << " scans, " << counts_.refused << " refused; a pose in "
    << params_.fixed_frame << " for " << counts_.poses << ", " << counts_.untransformed
    << " tracked without a transform to " << params_.fixed_frame << ", " << counts_.searching
    << " SEARCHING, " << counts_.lost << " LOST";
  return s.str();
}

void BoxTrackerNode::scanCallback(const sensor_msgs::LaserScan::ConstPtr& msg) {
  ++counts_.scans;
  Scan scan = scanFromMessage(*msg);
  // The laser's pose at the stamp and frame_velocity_interval before it, from tf: placing the
  // box, and for a scan whose beams are not simultaneous (time_increment > 0) the laser's own
  // motion first, which the tracker takes out of the sweep (a constant twist over it).
  tf2::Transform now, before;
  const bool swept = scan.time_increment > 0.0;
  bool placed = swept && lookUp(msg->header.frame_id, msg->header.stamp, &now, &before);
  if (placed) {
    auto pose = [](const tf2::Transform& t) {
      return Eigen::Vector3d(t.getOrigin().x(), t.getOrigin().y(), laserYaw(t));
    };
    scan.sensor_velocity = sensorVelocity(pose(before), pose(now), params_.frame_velocity_interval);
    if (last_laser_) scan.sensor_motion = sensorMotion(pose(*last_laser_), pose(now));
  }
  // The motion is since the last scan the tracker took: none after one it refused or one that
  // could not be placed (it falls back on sensor_velocity).
  const TrackEstimate estimate = tracker_->update(scan);
  if (placed && estimate.error.empty())
    last_laser_ = now;
  else
    last_laser_.reset();
  if (!estimate.error.empty()) {
    // The core left its track untouched: the scan is as good as not received.
    ++counts_.refused;
    ROS_WARN_STREAM_THROTTLE(1.0, "scan refused (frame '" << msg->header.frame_id << "', stamp "
                                                          << msg->header.stamp
                                                          << "): " << estimate.error);
    return;
  }
  const ros::Time& stamp = msg->header.stamp;
  const std::string& frame = params_.fixed_frame;

  if (!estimate.has_pose) {
    ++(estimate.status == TrackStatus::LOST ? counts_.lost : counts_.searching);
    state_pub_.publish(toBoxStateMsg(estimate, nullptr, frame, stamp));
    if (!shown_) return;
    if (estimate.status == TrackStatus::LOST) {
      marker_pub_.publish(toTrackMarkers(*shown_, estimate.status, false, 0, params_.tracker, frame,
                                         stamp, params_.marker_lifetime));
    } else {
      marker_pub_.publish(deleteTrackMarkers(frame, stamp));
      shown_.reset();
    }
    return;
  }

  if (!swept) placed = lookUp(msg->header.frame_id, stamp, &now, &before);
  if (!placed) {
    // No box_pose (the controller must not act on a pose it cannot place), but box_state still
    // says the box is tracked, in the one frame the estimate is known in: the scan's own,
    // named by its header (velocity relative to the laser).
    ++counts_.untransformed;
    FixedFrameEstimate in_scan_frame;
    in_scan_frame.pose = estimate.pose;
    in_scan_frame.velocity = estimate.velocity;
    in_scan_frame.covariance = estimate.covariance;
    state_pub_.publish(toBoxStateMsg(estimate, &in_scan_frame, msg->header.frame_id, stamp));
    return;
  }
  ++counts_.poses;
  const FixedFrameEstimate fixed =
      toFixedFrame(estimate, now, before, params_.frame_velocity_interval);
  pose_pub_.publish(toPoseMsg(fixed, frame, stamp));  // has_pose: status is TRACKING
  state_pub_.publish(toBoxStateMsg(estimate, &fixed, frame, stamp));
  marker_pub_.publish(toTrackMarkers(fixed, estimate.status, estimate.matched, estimate.faces,
                                     params_.tracker, frame, stamp, params_.marker_lifetime));
  shown_ = fixed;
}

}  // namespace point_push
