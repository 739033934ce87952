# The controller node's state, every control tick (topic `push_status`).
# header.stamp: the tick's time; header.frame_id: the controller's fixed frame.

uint8 IDLE=0      # no goal
uint8 APPROACH=1  # driving to the pre-contact pose behind the contact point, round the box and the map
uint8 CONTACT=2   # creeping forward until the pushing tip touches the box
uint8 PUSH=3      # pushing with the feedback table
uint8 DONE=4      # the box is at the goal: stopped
uint8 STOPPED=5   # a safety stop or a cancel: stopped until the next push_to (reason says why)
uint8 BACK_OFF=6  # the contact was lost (or the robot stood too near the box): backing clear of it
uint8 SEARCH=7    # the goal came with the box out of view: turning in place until it is tracked

uint8 TABLE_INTERPOLATED=0  # the pose is inside the table's samples: phi interpolated
uint8 TABLE_FALLBACK=1      # outside their hull, inside the domain: phi from the hull's nearest face
uint8 TABLE_UNUSED=2        # not pushing

Header header
uint8 phase
string phase_name
geometry_msgs/Pose2D goal       # box goal pose in the fixed frame
float64 distance_to_goal        # [m] box centre to goal
float64 angle_to_goal           # [rad] box heading minus the goal's, wrapped
float64 phi                     # [rad] pushing angle from the table (PUSH)
uint8 table_status
float64 contact_gap             # [m] pushing tip short of the contact face (< 0: pressing into it)
string reason                   # why it stopped (DONE, STOPPED), else empty
geometry_msgs/Twist command     # what was published on cmd_vel this tick
string law                      # the law deciding now: table, replan, or adaptive: table / adaptive: replan (~law)
float64 friction_excess         # adaptive: the estimated one-sided support friction excess c (0: nominal)
float64 friction_confidence     # adaptive: |c| / its standard error (the law acts from 4 on)
int32 recontacts                # re-approaches after a lost contact in this push (~max_recontacts)
