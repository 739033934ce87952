// The sim node: see include/point_push/ros/sim_node.h and config/sim.yaml.
#include "point_push/ros/sim_node.h"

#include <ros/ros.h>

int main(int argc, char** argv) {
  ros::init(argc, argv, "sim");
  point_push::SimNode node(ros::NodeHandle(), ros::NodeHandle("~"));
  if (!node.initialize()) return 1;
  node.run();
  return 0;
}
