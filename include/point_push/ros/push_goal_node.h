// The push_goal node: a one-shot actionlib client of the controller (`push_box`) for launch files
// and `make demo`. Sends ~goal (again every ~retry_period while the controller rejects it: the
// tracker needs a few scans first), waits for the result (or ~timeout, then cancels), records
// the robot's path (tf2) and the box's true (`ground_truth/box_pose`, simulation) and tracked
// (`box_pose`) paths, then writes ~out_dir/paths.csv and ~out_dir/outcome.json and prints the
// outcome as one JSON object on its last line: {"reached", "final_error": [dx, dy, dtheta],
// "time", "path_length", "phase", "reason"} measured from the true box pose when there is one
// (else the tracked one). Exits 0 when the box was delivered, 3 when not, 1 on bad parameters.
#pragma once

#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <ros/node_handle.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include <Eigen/Core>
#include <string>
#include <vector>

namespace point_push {

struct PushGoalParams {
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();  ///< ~goal [x, y, theta] in ~frame_id; required
  std::string frame_id = "odom";                   ///< ~frame_id
  std::string base_frame = "base_link";            ///< ~base_frame (the robot's path)
  double retry_period = 0.5;                       ///< ~retry_period [s]
  double timeout = 180.0;                          ///< ~timeout [s] of (simulated) time
  std::string out_dir;                             ///< ~out_dir: where to write; "" = nowhere
  std::string validate() const;
};

std::string readParameters(const ros::NodeHandle& private_nh, PushGoalParams* params,
                           bool* have_goal);

class PushGoalNode {
 public:
  PushGoalNode(const ros::NodeHandle& nh, const ros::NodeHandle& private_nh);
  /// Runs to the end; returns the process exit status.
  int run();

 private:
  ros::NodeHandle nh_, private_nh_;
  PushGoalParams params_;
};

}  // namespace point_push
