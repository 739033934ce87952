// Test helper of the ROS tests: wait on the wall clock (valid under use_sim_time too) until a
// condition holds.
#pragma once

#include <ros/ros.h>

#include <functional>

namespace point_push_test {

/// Polls `done` every 2 ms until it holds or `wall_seconds` have passed; returns its last value.
inline bool waitFor(const std::function<bool()>& done, double wall_seconds) {
  const ros::WallTime give_up = ros::WallTime::now() + ros::WallDuration(wall_seconds);
  while (ros::ok() && ros::WallTime::now() < give_up) {
    if (done()) return true;
    ros::WallDuration(0.002).sleep();
  }
  return done();
}

}  // namespace point_push_test
