// The static_frames node: see include/point_push/ros/static_frames_node.h.
#include "point_push/ros/static_frames_node.h"

#include <ros/ros.h>

int main(int argc, char** argv) {
  ros::init(argc, argv, "static_frames");
  point_push::StaticFramesNode node(ros::NodeHandle("~"));
  if (!node.initialize()) return 1;
  ros::spin();  // the latched /tf_static publisher lives as long as the node
  return 0;
}
