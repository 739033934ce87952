# The planner node (launch/planner.launch): the parameter reference. Loaded privately (~name);
# every parameter is checked at start-up, and the node exits non-zero with a ROS_FATAL that names
# a bad one (wrong type, out of range, unknown name). A service request that leaves speed,
# segments or max_angle at 0 gets the value below.
#
# Service  plan_push (point_push/PlanPush): start and goal pose -> pushing angles, final time, path
# Topics   plan (nav_msgs/Path, latched): the last successful plan
#          ~markers (visualization_msgs/MarkerArray, latched): its path and the start and goal
#          outlines of the body's footprint

# body_file: path of the body YAML (config/box.yaml is that format's reference). Required; set by
# the launch file's `body_file` argument, default $(find point_push)/config/box.yaml (a YAML file
# cannot use $(find)).

# [m/s] constant pushing speed v_c (> 0); 0.1 m/s as in the thesis's case study (Sec. 3.3.1).
speed: 0.1

# [-] number N of equal time segments, each with its own constant pushing angle (>= 1, integer,
# within the planner's limit; thesis Fig. 3.2; six in Sec. 3.3.1). More segments: finer control,
# a larger problem.
segments: 6

# [rad] bound phi_max on every pushing angle, in (0, pi/2) (Eq. 3.9: atan of the contact friction
# coefficient, so that the contact does not slip; Sec. 3.3.1's 0.45 rad is a coefficient of 0.48).
max_angle: 0.45

# Frame of the request's start and goal poses and of the published path and markers; REP 105:
# odom (or map), not starting with '/'.
frame_id: odom

# [s] wall-clock limit of one request's solve, in (0, 600]. The solver stops after the iteration
# that passes it (an iteration takes milliseconds, at most about 0.3 s for the largest request
# accepted) and the request is answered with success: false and a message starting "deadline",
# with the closest pose found so far. The thesis's case takes about 10 ms, a 14 m goal at 0.1 m/s
# about 10 s (one core); the other threads serve meanwhile.
deadline: 30.0

# [-] requests solved at once, in 1..64 (one thread each). A further request waits for a free
# thread, at most one deadline: with 2 or more, one slow request cannot hold up a normal one.
threads: 4

# Every request is also bounded before it is solved (the planner's limits; a refusal names the
# field): speed in [0.01, 5] m/s, the goal within 20 m of the start, |x|, |y| <= 1e4 m, |theta| <=
# 100 rad (wrapped into [-pi, pi]), and the integration work the speed, distance and segments
# imply.
