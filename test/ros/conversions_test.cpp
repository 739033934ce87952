// gtest without a master: the message conversions of include/point_push/ros/conversions.h.
#include "point_push/ros/conversions.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "point_push/mechanics/body.h"

namespace point_push {
namespace {

constexpr double kPi = 3.14159265358979323846;

double yaw(const geometry_msgs::Quaternion& q) {
  return std::atan2(2.0 * (q.w * q.z + q.x * q.y), 1.0 - 2.0 * (q.y * q.y + q.z * q.z));
}

TEST(Conversions, Pose2DRoundTrip) {
  const Eigen::Vector3d pose(1.5, -0.25, 2.0);
  const geometry_msgs::Pose2D msg = toPose2D(pose);
  EXPECT_EQ(msg.x, 1.5);
  EXPECT_EQ(msg.y, -0.25);
  EXPECT_EQ(msg.theta, 2.0);
  EXPECT_EQ(toEigen(msg), pose);
}

TEST(Conversions, YawToQuaternionIsAUnitRotationAboutZ) {
  for (double theta : {0.0, 0.3, -1.2, kPi / 2, 3.0, -3.0}) {
    const geometry_msgs::Quaternion q = yawToQuaternion(theta);
    EXPECT_EQ(q.x, 0.0);
    EXPECT_EQ(q.y, 0.0);
    EXPECT_NEAR(q.z * q.z + q.w * q.w, 1.0, 1e-15);
    EXPECT_NEAR(yaw(q), theta, 1e-12) << theta;  // all within (-pi, pi): no wrapping
  }
}

// Issue 13, item 8: a non-unit quaternion is the rotation it is a multiple of ((0, 0, 5, 5) is
// 90 deg, not the 135 deg the unit-norm formula gave), and one with no rotation is refused
// (all-zero: what a hand-typed `rosservice call` sends without an orientation; it read as yaw 0).
TEST(Conversions, QuaternionToYawTakesAnyNormAndRefusesZero) {
  geometry_msgs::Quaternion q;
  q.z = 5.0;
  q.w = 5.0;
  EXPECT_NEAR(quaternionToYaw(q), kPi / 2, 1e-12);
  EXPECT_EQ(quaternionProblem(q), "");
  // Any positive multiple of a unit quaternion about z (fixed seed sequence of yaws and scales):
  // the same heading to rounding (1e-12 rad).
  for (int k = 0; k < 50; ++k) {
    const double theta = -3.1 + 0.124 * k, scale = std::pow(10.0, -5.0 + 0.2 * k);
    geometry_msgs::Quaternion m = yawToQuaternion(theta);
    m.z *= scale;
    m.w *= scale;
    EXPECT_NEAR(quaternionToYaw(m), theta, 1e-12) << theta << " x" << scale;
  }
  const geometry_msgs::Quaternion zero;
  EXPECT_TRUE(std::isnan(quaternionToYaw(zero)));
  EXPECT_NE(quaternionProblem(zero).find("zero norm"), std::string::npos)
      << quaternionProblem(zero);
  geometry_msgs::Quaternion nan = yawToQuaternion(0.3);
  nan.x = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(std::isnan(quaternionToYaw(nan)));
  EXPECT_NE(quaternionProblem(nan).find("not finite"), std::string::npos);
  geometry_msgs::Quaternion huge = yawToQuaternion(0.3);
  huge.z *= 1e300;  // the squared norm overflows: no rotation can be read
  huge.w *= 1e300;
  EXPECT_TRUE(std::isnan(quaternionToYaw(huge)));
}

TEST(Conversions, ZeroFieldsTakeTheDefaultsOthersPassUnchanged) {
  PushTask defaults;
  defaults.speed = 0.2;
  defaults.segments = 5;
  defaults.max_angle = 0.4;

  PlanPush::Request request;
  request.start = toPose2D(Eigen::Vector3d(0.1, 0.2, 0.3));
  request.goal = toPose2D(Eigen::Vector3d(1.0, 0.3, 0.0));
  PlanRequest query = toPlanRequest(request, defaults);
  EXPECT_EQ(query.start, Eigen::Vector3d(0.1, 0.2, 0.3));
  EXPECT_EQ(query.goal, Eigen::Vector3d(1.0, 0.3, 0.0));
  EXPECT_EQ(query.task.speed, 0.2);
  EXPECT_EQ(query.task.segments, 5);
  EXPECT_EQ(query.task.max_angle, 0.4);

  request.speed = 0.5;
  request.segments = 8;
  request.max_angle = 0.3;
  query = toPlanRequest(request, defaults);
  EXPECT_EQ(query.task.speed, 0.5);
  EXPECT_EQ(query.task.segments, 8);
  EXPECT_EQ(query.task.max_angle, 0.3);

  // Bad values reach the planner, whose validation refuses them with its message.
  request.speed = -0.1;
  request.segments = -1;
  request.max_angle = std::numeric_limits<double>::quiet_NaN();
  query = toPlanRequest(request, defaults);
  EXPECT_EQ(query.task.speed, -0.1);
  EXPECT_EQ(query.task.segments, -1);
  EXPECT_TRUE(std::isnan(query.task.max_angle));
}

TEST(Conversions, PathHasOnePoseStampedPerSample) {
  const std::vector<Eigen::Vector4d> samples = {Eigen::Vector4d(0.0, 0.0, 0.0, 0.0),
                                                Eigen::Vector4d(0.005, 0.0005, 0.0, 0.01),
                                                Eigen::Vector4d(10.5, 1.0, 0.3, -0.2)};
  const ros::Time stamp(100, 250000000);
  const nav_msgs::Path path = toPathMsg(samples, "odom", stamp);
  EXPECT_EQ(path.header.frame_id, "odom");
  EXPECT_EQ(path.header.stamp, stamp);
  ASSERT_EQ(path.poses.size(), samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const geometry_msgs::PoseStamped& p = path.poses[i];
    EXPECT_EQ(p.header.frame_id, "odom");
    EXPECT_EQ(p.header.stamp, stamp + ros::Duration(samples[i][0]));
    EXPECT_EQ(p.pose.position.x, samples[i][1]);
    EXPECT_EQ(p.pose.position.y, samples[i][2]);
    EXPECT_EQ(p.pose.position.z, 0.0);
    EXPECT_NEAR(yaw(p.pose.orientation), samples[i][3], 1e-12);
  }
  EXPECT_EQ(path.poses.back().header.stamp, ros::Time(110, 750000000));
}

// A time ros::Time or ros::Duration cannot hold is refused with std::out_of_range (which the
// node answers as success: false), not ros's "Duration is out of dual 32-bit range" escaping the
// service callback; NaN (undefined behaviour in ros::Duration) too.
TEST(Conversions, PathTimesBeyondRosTimeAreRefused) {
  const ros::Time stamp(1.8e9);
  for (double t : {1e10, 3e9, -1.0, std::numeric_limits<double>::quiet_NaN(),
                   std::numeric_limits<double>::infinity()}) {
    const std::vector<Eigen::Vector4d> samples = {Eigen::Vector4d(0, 0, 0, 0),
                                                  Eigen::Vector4d(t, 1, 0, 0)};
    EXPECT_THROW(toPathMsg(samples, "odom", stamp), std::out_of_range) << t;
  }
  // Up to the last representable second is fine.
  const std::vector<Eigen::Vector4d> far = {Eigen::Vector4d(2e9, 1, 0, 0)};
  EXPECT_EQ(toPathMsg(far, "odom", stamp).poses.at(0).header.stamp.sec, 3800000000u);
}

PlanResult solvedResult() {
  PlanResult r;
  r.status = PlanStatus::kSolved;
  r.success = true;
  r.final_time = 11.0;
  r.angles = {-0.4, 0.0, 0.4};
  r.final_pose = Eigen::Vector3d(1.0, 0.3, 0.0);
  r.terminal_error = Eigen::Vector3d(1e-5, -2e-5, 3e-5);
  r.path = {Eigen::Vector4d(0, 0, 0, 0), Eigen::Vector4d(11.0, 1.0, 0.3, 0.0)};
  return r;
}

TEST(Conversions, ResponseOfASolvedPlan) {
  PlanPush::Response res;
  toResponse(solvedResult(), "map", ros::Time(5, 0), &res);
  EXPECT_TRUE(res.success);
  EXPECT_EQ(res.angles, (std::vector<double>{-0.4, 0.0, 0.4}));
  EXPECT_EQ(res.final_time, 11.0);
  EXPECT_EQ(res.path.header.frame_id, "map");
  EXPECT_EQ(res.path.poses.size(), 2u);
  EXPECT_EQ(res.closest_pose.x, 1.0);
  EXPECT_EQ(res.closest_pose.y, 0.3);
  EXPECT_EQ(res.terminal_error, (std::vector<double>{1e-5, -2e-5, 3e-5}));
}

TEST(Conversions, ResponseOfAnUnreachableGoalReportsTheClosestPose) {
  PlanResult r = solvedResult();
  r.status = PlanStatus::kUnreachable;
  r.success = false;
  r.message = "no start reached the goal";
  r.final_pose = Eigen::Vector3d(0.9, 0.1, 0.2);
  r.terminal_error = Eigen::Vector3d(-0.1, -0.2, 0.2);
  PlanPush::Response res;
  toResponse(r, "odom", ros::Time(5, 0), &res);
  EXPECT_FALSE(res.success);
  EXPECT_EQ(res.message, "no start reached the goal");
  EXPECT_EQ(res.closest_pose.theta, 0.2);
  EXPECT_EQ(res.terminal_error, (std::vector<double>{-0.1, -0.2, 0.2}));
}

TEST(Conversions, ResponseOfARefusedRequestHasNoPose) {
  PlanResult r;  // kInvalidRequest
  r.message = "segments: must be >= 1 (got -1)";
  PlanPush::Response res;
  toResponse(r, "odom", ros::Time(5, 0), &res);
  EXPECT_FALSE(res.success);
  EXPECT_EQ(res.message, r.message);
  EXPECT_TRUE(res.angles.empty());
  EXPECT_TRUE(res.path.poses.empty());
  EXPECT_TRUE(res.terminal_error.empty());

  // A failure never goes out without a message.
  r.message.clear();
  toResponse(r, "odom", ros::Time(5, 0), &res);
  EXPECT_EQ(res.message, toString(PlanStatus::kInvalidRequest));
  EXPECT_FALSE(res.message.empty());
}

TEST(Conversions, FootprintOutlineOfARotatedBox) {
  const Body box = Body::thesisBox();  // 0.3 m x 0.3 m, centred on the centre of mass
  const std::vector<geometry_msgs::Point> outline =
      footprintOutline(box, Eigen::Vector3d(1.0, 2.0, kPi / 2));
  ASSERT_EQ(outline.size(), 5u);
  // Body (+0.15, +0.15) rotated by pi/2 is (-0.15, +0.15).
  EXPECT_NEAR(outline[0].x, 0.85, 1e-12);
  EXPECT_NEAR(outline[0].y, 2.15, 1e-12);
  // Body (-0.15, -0.15) -> (+0.15, -0.15).
  EXPECT_NEAR(outline[2].x, 1.15, 1e-12);
  EXPECT_NEAR(outline[2].y, 1.85, 1e-12);
  EXPECT_EQ(outline[4].x, outline[0].x);  // closed
  EXPECT_EQ(outline[4].y, outline[0].y);
}

TEST(Conversions, FootprintOutlineFollowsAnOffCentreMass) {
  // Mass 5 cm towards +x of the box's middle: the footprint's centre is 5 cm behind it.
  const Body box = Body::thesisBox(Eigen::Vector2d(0.05, 0.0));
  const std::vector<geometry_msgs::Point> outline = footprintOutline(box, Eigen::Vector3d::Zero());
  EXPECT_NEAR(outline[0].x, 0.10, 1e-12);
  EXPECT_NEAR(outline[1].x, -0.20, 1e-12);
}

TEST(Conversions, MarkersShowThePathAndBothOutlines) {
  const Body box = Body::thesisBox();
  const std::vector<Eigen::Vector4d> samples = {Eigen::Vector4d(0, 0, 0, 0),
                                                Eigen::Vector4d(1, 0.1, 0, 0),
                                                Eigen::Vector4d(2, 0.2, 0.01, 0.1)};
  const visualization_msgs::MarkerArray markers =
      toMarkers(box, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.2, 0.01, 0.1), samples, "odom",
                ros::Time(3, 0));
  ASSERT_EQ(markers.markers.size(), 3u);
  EXPECT_EQ(markers.markers[0].ns, "path");
  EXPECT_EQ(markers.markers[1].ns, "start");
  EXPECT_EQ(markers.markers[2].ns, "goal");
  for (const visualization_msgs::Marker& m : markers.markers) {
    EXPECT_EQ(m.header.frame_id, "odom");
    EXPECT_EQ(m.header.stamp, ros::Time(3, 0));
    EXPECT_EQ(m.type, visualization_msgs::Marker::LINE_STRIP);
    EXPECT_EQ(m.action, visualization_msgs::Marker::ADD);
    EXPECT_GT(m.scale.x, 0.0);
    EXPECT_EQ(m.color.a, 1.0f);
    EXPECT_EQ(m.pose.orientation.w, 1.0);
  }
  ASSERT_EQ(markers.markers[0].points.size(), 3u);
  EXPECT_EQ(markers.markers[0].points[2].y, 0.01);
  EXPECT_EQ(markers.markers[1].points.size(), 5u);
  EXPECT_EQ(markers.markers[2].points.size(), 5u);
}

}  // namespace
}  // namespace point_push
