#include "point_push/ros/conversions.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace point_push {

Eigen::Vector3d toEigen(const geometry_msgs::Pose2D& pose) {
  return Eigen::Vector3d(pose.x, pose.y, pose.theta);
}

geometry_msgs::Pose2D toPose2D(const Eigen::Vector3d& pose) {
  geometry_msgs::Pose2D msg;
  msg.x = pose.x();
  msg.y = pose.y();
  msg.theta = pose.z();
  return msg;
}

namespace {
/// Below this squared norm a quaternion is taken as zero: no rotation can be read from it.
constexpr double kMinQuaternionNorm2 = 1e-12;
}  // namespace

std::string quaternionProblem(const geometry_msgs::Quaternion& q) {
  if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z) || !std::isfinite(q.w))
    return "orientation: not finite";
  const double n2 = q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w;
  if (!(n2 >= kMinQuaternionNorm2) || !std::isfinite(n2))
    return "orientation: the quaternion has zero norm (no rotation; yaw 0 is w: 1)";
  return "";
}

double quaternionToYaw(const geometry_msgs::Quaternion& q) {
  if (!quaternionProblem(q).empty()) return std::numeric_limits<double>::quiet_NaN();
  // The form homogeneous in q (w^2 + x^2 - y^2 - z^2 for 1 - 2(y^2 + z^2)): both arguments scale
  // with |q|^2, so a non-unit quaternion gives the heading of the rotation it stands for.
  return std::atan2(2 * (q.w * q.z + q.x * q.y), q.w * q.w + q.x * q.x - q.y * q.y - q.z * q.z);
}

geometry_msgs::Quaternion yawToQuaternion(double theta) {
  geometry_msgs::Quaternion q;
  q.x = 0.0;
  q.y = 0.0;
  q.z = std::sin(0.5 * theta);
  q.w = std::cos(0.5 * theta);
  return q;
}

PlanRequest toPlanRequest(const PlanPush::Request& request, const PushTask& defaults) {
  PlanRequest query;
  query.start = toEigen(request.start);
  query.goal = toEigen(request.goal);
  // Exact comparisons on purpose: 0 is the message's "not given" (a field left at its
  // default), not a small number. NaN compares unequal and reaches the planner's validation.
  query.task.speed = request.speed == 0.0 ? defaults.speed : request.speed;
  query.task.segments = request.segments == 0 ? defaults.segments : request.segments;
  query.task.max_angle = request.max_angle == 0.0 ? defaults.max_angle : request.max_angle;
  return query;
}

nav_msgs::Path toPathMsg(const std::vector<Eigen::Vector4d>& samples, const std::string& frame_id,
                         const ros::Time& stamp) {
  nav_msgs::Path path;
  path.header.frame_id = frame_id;
  path.header.stamp = stamp;
  path.poses.reserve(samples.size());
  // ros::Time holds unsigned 32-bit seconds, ros::Duration signed ones, and both throw
  // std::runtime_error beyond (and NaN is undefined behaviour): check first, naming the sample.
  const double latest = std::numeric_limits<uint32_t>::max() - stamp.toSec();
  for (const Eigen::Vector4d& s : samples) {
    if (!(s[0] >= 0.0 && s[0] <= latest && s[0] <= std::numeric_limits<int32_t>::max())) {
      std::ostringstream os;
      os << "path time " << s[0] << " s after " << stamp.toSec() << " s is not a ros::Time";
      throw std::out_of_range(os.str());
    }
    geometry_msgs::PoseStamped pose;
    pose.header.frame_id = frame_id;
    pose.header.stamp = stamp + ros::Duration(s[0]);
    pose.pose.position.x = s[1];
    pose.pose.position.y = s[2];
    pose.pose.position.z = 0.0;
    pose.pose.orientation = yawToQuaternion(s[3]);
    path.poses.push_back(pose);
  }
  return path;
}

void toResponse(const PlanResult& result, const std::string& frame_id, const ros::Time& stamp,
                PlanPush::Response* response) {
  response->success = result.success;
  response->message = result.message;
  if (!result.success && response->message.empty()) response->message = toString(result.status);
  response->angles = result.angles;
  response->final_time = result.final_time;
  response->path = toPathMsg(result.path, frame_id, stamp);
  if (result.status == PlanStatus::kInvalidRequest) {
    response->closest_pose = geometry_msgs::Pose2D();
    response->terminal_error.clear();
    return;
  }
  response->closest_pose = toPose2D(result.final_pose);
  response->terminal_error.assign(result.terminal_error.data(), result.terminal_error.data() + 3);
}

std::vector<geometry_msgs::Point> footprintOutline(const Body& body, const Eigen::Vector3d& pose) {
  const Eigen::Vector2d half = 0.5 * body.footprint();
  const Eigen::Vector2d centre = body.footprintCentre();
  const double c = std::cos(pose.z());
  const double s = std::sin(pose.z());
  // Counter-clockwise from the (+x, +y) corner, closed.
  const double signs[5][2] = {{1, 1}, {-1, 1}, {-1, -1}, {1, -1}, {1, 1}};
  std::vector<geometry_msgs::Point> outline;
  outline.reserve(5);
  for (const auto& sign : signs) {
    const Eigen::Vector2d b = centre + Eigen::Vector2d(sign[0] * half.x(), sign[1] * half.y());
    geometry_msgs::Point p;
    p.x = pose.x() + c * b.x() - s * b.y();
    p.y = pose.y() + s * b.x() + c * b.y();
    p.z = 0.0;
    outline.push_back(p);
  }
  return outline;
}

namespace {

visualization_msgs::Marker lineStrip(const std::string& ns, const std::string& frame_id,
                                     const ros::Time& stamp, float r, float g, float b) {
  visualization_msgs::Marker m;
  m.header.frame_id = frame_id;
  m.header.stamp = stamp;
  m.ns = ns;
  m.id = 0;
  m.type = visualization_msgs::Marker::LINE_STRIP;
  m.action = visualization_msgs::Marker::ADD;
  m.pose.orientation.w = 1.0;  // points are given in frame_id itself
  m.scale.x = 0.01;            // [m] line width
  m.color.r = r;
  m.color.g = g;
  m.color.b = b;
  m.color.a = 1.0f;
  return m;
}

}  // namespace

visualization_msgs::MarkerArray toMarkers(const Body& body, const Eigen::Vector3d& start,
                                          const Eigen::Vector3d& goal,
                                          const std::vector<Eigen::Vector4d>& samples,
                                          const std::string& frame_id, const ros::Time& stamp) {
  visualization_msgs::MarkerArray markers;
  visualization_msgs::Marker path = lineStrip("path", frame_id, stamp, 0.1f, 0.4f, 1.0f);
  path.points.reserve(samples.size());
  for (const Eigen::Vector4d& s : samples) {
    geometry_msgs::Point p;
    p.x = s[1];
    p.y = s[2];
    p.z = 0.0;
    path.points.push_back(p);
  }
  markers.markers.push_back(path);
  visualization_msgs::Marker start_box = lineStrip("start", frame_id, stamp, 0.6f, 0.6f, 0.6f);
  start_box.points = footprintOutline(body, start);
  markers.markers.push_back(start_box);
  visualization_msgs::Marker goal_box = lineStrip("goal", frame_id, stamp, 0.1f, 0.8f, 0.2f);
  goal_box.points = footprintOutline(body, goal);
  markers.markers.push_back(goal_box);
  return markers;
}

}  // namespace point_push
