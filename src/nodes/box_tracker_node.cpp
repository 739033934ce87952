// The box tracker node: see include/point_push/ros/box_tracker_node.h and config/tracker.yaml.
#include "point_push/ros/box_tracker_node.h"

#include <ros/ros.h>

#include <iostream>

int main(int argc, char** argv) {
  ros::init(argc, argv, "box_tracker");
  point_push::BoxTrackerNode node(ros::NodeHandle(), ros::NodeHandle("~"));
  if (!node.initialize()) return 1;
  ros::spin();
  // At shutdown (Ctrl-C, or replay.launch ending with its bag): what came of the scans. On
  // stdout, since rosconsole is already shut down once spin() returns.
  std::cout << node.summary() << std::endl;
  return 0;
}
