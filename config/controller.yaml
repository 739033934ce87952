# The controller node (point_push controller_node): pushes the tracked box to a goal with the
# feedback table. Loaded privately (~); every parameter is checked at start-up and an unknown one
# is an error. The pushing speed and angle limit are the table's own (it was planned for them).

# table_file: required, a feedback table (`point_push build-table`; config/default.table is the
#             thesis grid for config/box.yaml); set by the launch files
# body_file: required, the body YAML the table was built for (checked against the table)

rate: 40.0                  # [Hz] control ticks (a stale pose is noticed within one: 25 ms)
tick_timeout: 0.25          # [s] wall time without a tick (a dead /clock under use_sim_time, a stuck
                            # spinner) after which a watchdog publishes a zero cmd_vel and stops the
                            # push; in [2 / rate, 5]
fixed_frame: odom           # frame of box_pose, of goals (push_box transforms into it) and of the status
base_frame: base_link       # the robot (tf2: fixed_frame -> base_frame)

# --- the pushing law (doc/control.md, "The pushing laws")
law: adaptive               # adaptive (default): the table law until the friction estimate from the
                            #   tracked poses is confident of a one-sided disturbance, then
                            #   re-planning on the estimated body (Sec. 4.4's future work); from a
                            #   start no direct plan reaches, re-planning with loops at once;
                            # table: the thesis's feedback table (Sec. 4.2), goals only within its
                            #   domain, stops at the goal line;
                            # replan: Ipopt re-plans from every measured pose (beyond the thesis),
                            #   on a worker thread, the table deciding until the first plan.
                            # replan and adaptive accept goals beyond the table's domain.
replan_period: 0.25         # [s] between re-plans (replan, adaptive); in [0.025, 60]
replan_deadline: 0.25       # [s] wall-clock limit of one re-plan; a late answer is not used; in (0, 10]
allow_loops: true           # plan a loop when no direct approach of <= 30 s reaches the goal
loop_lead_in: 0.0           # [m] a loop comes round to the pose this far behind the goal, lined up
                            # with it; the direct approach takes over from there; 0: onto the goal
                            # itself; in [0, 10]. 0.5 delivers more of the randomized campaign but
                            # less precisely (doc/control.md, "The randomized campaign")
contact_offset: false       # adaptive: plan with the contact where the tip is along the face (it
                            # slides 1-5 cm in loops), and estimate c with each turn at that offset

# --- goals: the actionlib server push_box (point_push/PushBoxAction)
transform_timeout: 1.0      # [s] a push_box goal in another frame waits this long for its
                            # transform, then is rejected (push_to does not wait); in [0, 60]
goal_topic: push_box_simple/goal  # geometry_msgs/PoseStamped goals sent to push_box: set rviz's
                            # "2D Nav Goal" tool to this topic (as move_base_simple/goal for move_base)

# --- goal
goal_position_tolerance: 0.02   # [m] stop within this of the goal position ...
goal_angle_tolerance: 0.05      # [rad] ... and of its heading (thesis Sec. 4.2)
final_position_tolerance: 0.05  # [m] pushing only moves the box on: if it crosses the goal line
final_angle_tolerance: 0.1      # [rad] first, stop; DONE within these, else STOPPED "passed the goal"
near_miss_loops: 0              # a law that loops takes a crossing within the final but not the goal
                                # tolerances round again, this often a push, before it is DONE
loop_margin: 2.5              # [m] with law replan/adaptive (loops allowed) the goal line does not stop
                              # the push; the box this much farther from the goal than at the start does

# --- the robot
pusher_point: [0.215, 0.0]  # [m] centre of the round pushing tip in base_link (config/world.yaml's pusher_x)
pusher_radius: 0.01         # [m] its radius
max_linear: 0.7             # [m/s] base limits (Turtlebot 2): every cmd_vel is within them
max_angular: 3.14           # [rad/s]
max_linear_accel: 0.3       # [m/s^2] (the Kobuki velocity smoother's)
max_angular_accel: 3.5      # [rad/s^2]

# --- safety
box_timeout: 0.25           # [s] a box pose older than this stops the robot: the zero cmd_vel follows
                            # within 0.275 s (one 40 Hz tick later). Poses come every 0.1 s (10 Hz
                            # scans); 0.25 rides out one scan the tracker could not place (0.2 s
                            # gave false stops in the simulated system: a pose 0.23 s old)
contact_loss_distance: 0.04 # [m] while pushing, the tip this far short of the face ...
contact_loss_offset: 0.06   # [m] ... or this far along it from the contact point (the box knocked aside) ...
contact_loss_timeout: 0.2   # [s] ... for this long: contact lost; back off and approach the box again
max_recontacts: 3           # re-approaches per push; the next loss ends the goal (aborted)
back_off_speed: 0.1         # [m/s] backing straight away from the box
back_off_timeout: 5.0       # [s] not clear of the box by then: stop
bumper_margin: 0.01         # [m] while pushing, the base's heading lags the tip's path: past the heading
                            # at which the bumper comes this near the box, back off and line up again
max_realignments: 20        # ... at most this often a push
heading_guard_band: 0.2     # [rad] a re-planned angle is scaled down this near that heading ...
heading_guard_distance: 0.5 # [m] ... while the box is farther than this from the goal
domain_margin: [0.1, 0.1, 0.2]  # [m, m, rad] the table's domain: its samples' bounding box grown by this

# --- approach: a path round the box and the map's walls (OMPL RRT-Connect, shortcut), followed by
# turning on the spot at its corners; the pushed face chosen for the goal (a symmetric box)
map_file: ''                # a YAML whose walls (config/world.yaml's schema) are the map; '': open floor
robot_radius: 0.165         # [m] bumper; the approach keeps max(this, tip reach) + approach_margin off
approach_margin: 0.05       # [m] obstacles (the follower cuts corners by at most ~1.5 cm)
approach_corner_tolerance: 0.03  # [m] a path corner counts as reached this near
approach_blind_timeout: 0.0      # [s] > 0: the box out of the laser's view while going round it, go
                                 # on with its last pose this long and wait at the pre-contact pose
                                 # for it (config/campaign.yaml: 30); 0: a lost or stale box stops
                                 # the approach too (the safety stops' contract)
choose_face: true           # a box symmetric under a quarter/half turn: push the face that suits the goal
search_turn_rate: 0.0       # [rad/s] > 0: a goal with the box out of view turns the robot in place (one
                            # turn at most) until the tracker has it; 0: such a goal is refused
approach_standoff: 0.12     # [m] pre-contact pose: the tip this far behind the contact point
approach_speed: 0.2         # [m/s]
approach_angular_speed: 0.8 # [rad/s]
approach_position_tolerance: 0.02  # [m]
approach_heading_tolerance: 0.03   # [rad]
contact_speed: 0.05         # [m/s] creeping to the face
contact_distance: 0.005     # [m] the tip this close to the face: push
contact_gain: 0.15          # [1/s] pull of the tip onto the contact point while pushing
