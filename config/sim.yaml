# The sim node (point_push sim_node): the simulated world on ROS. Loaded privately (~); every
# parameter is checked at start-up and an unknown one is an error. See include/point_push/ros/sim_node.h.

# world_file: required, the world YAML (config/world.yaml documents it); set by the launch files
# body_file: required, the body YAML (config/box.yaml); set by the launch files
world_body_file: ""   # the body the world simulates, if not body_file's (e.g. config/hidden_box.yaml)

rate_factor: 1.0      # simulated seconds per wall-clock second; 0 = as fast as it can (headless tests)
odom_rate: 50.0       # [Hz] odom, tf odom -> base_link and ground_truth/box_pose (also at every scan)
clock_rate: 200.0     # [Hz] /clock; cmd_vel is read this often
cmd_vel_timeout: 0.5  # [s] simulated time without a cmd_vel after which the robot stops (as a Kobuki does)
wait_for_subscribers: false  # wait (<= 30 s wall) for a scan subscriber before t = 0 (rosbag record)
duration: 0.0         # [s] simulated time after which the node exits; 0 = run until shut down

# script: [[duration, v, omega], ...]  # [s, m/s, rad/s] driven from t = 0 instead of cmd_vel (bags)
# friction_disturbance: [[support, scale, t_start, t_end], ...]  # support i's mu times scale
#                                      # between the simulated times [s] (thesis Sec. 4.3)
# robot_start: [x, y, theta]           # [m, m, rad] override the world file's starts
# box_start: [x, y, theta]

odom_frame: odom      # REP 105
base_frame: base_link
laser_frame: laser
tip_frame: pusher_tip  # the pushing tip's centre where its spring holds it (a tip sensor's frame)
