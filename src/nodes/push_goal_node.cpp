// The push_goal node: see include/point_push/ros/push_goal_node.h.
#include "point_push/ros/push_goal_node.h"

#include <ros/ros.h>

int main(int argc, char** argv) {
  ros::init(argc, argv, "push_goal");
  point_push::PushGoalNode node(ros::NodeHandle(), ros::NodeHandle("~"));
  return node.run();
}
