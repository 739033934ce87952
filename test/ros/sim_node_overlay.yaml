# sim_node.test: the robot at the origin, the box 1.5 m ahead (out of the robot's way).
robot_start: [0.0, 0.0, 0.0]
box_start: [1.5, 0.0, 0.3]
