// The planner node: see include/point_push/ros/planner_node.h and config/planner.yaml.
#include "point_push/ros/planner_node.h"

#include <ros/ros.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <thread>

namespace {

// Set by SIGINT / SIGTERM. roscpp's own handler would only request a shutdown, which then waits
// for the solves in progress; this flag also stops them (after their current iteration).
std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free, "set from a signal handler");

void onSignal(int) { g_stop = true; }

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "planner", ros::init_options::NoSigintHandler);
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  point_push::PlannerNode node(ros::NodeHandle(), ros::NodeHandle("~"), &g_stop);
  if (!node.initialize()) return 1;
  // Service callbacks run concurrently on these threads: a slow solve holds one of them.
  ros::AsyncSpinner spinner(node.threads());
  spinner.start();
  // The wait ros::waitForShutdown() does (it polls ros::ok() every 50 ms), also ending on the
  // signal flag; ros::ok() turns false when the master shuts the node down.
  while (ros::ok() && !g_stop) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  g_stop = true;   // solves in progress stop and answer
  spinner.stop();  // joins the threads once their callbacks have returned
  ros::shutdown();
  return 0;
}
