// The controller node: see include/point_push/ros/controller_node.h and config/controller.yaml.
#include "point_push/ros/controller_node.h"

#include <ros/ros.h>

int main(int argc, char** argv) {
  ros::init(argc, argv, "controller");
  point_push::ControllerNode node(ros::NodeHandle(), ros::NodeHandle("~"));
  if (!node.initialize()) return 1;
  ros::spin();
  return 0;
}
