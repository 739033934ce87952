// The box tracker node: see include/point_push/ros/box_tracker_node.h and config/tracker.yaml.
#include "point_push/ros/box_tracker_node.h"

#include <ros/ros.h>

int main(int argc, char** argv) {
  ros::init(argc, argv, "box_tracker");
  point_push::BoxTrackerNode node(ros::NodeHandle(), ros::NodeHandle("~"));
  if (!node.initialize()) return 1;
  ros::spin();
  return 0;
}
