# The box tracker's full estimate for one scan (box_tracker node, topic `box_state`).
# geometry_msgs/PoseWithCovarianceStamped on `box_pose` carries the pose alone, for rviz and
# generic consumers; this adds what the controller and a user debugging the tracker need.
#
# header.stamp: the scan's stamp; header.frame_id: the tracker's fixed frame (~fixed_frame), or,
# for a TRACKING box that tf could not place in it at that stamp, the scan's own frame (the pose
# and covariance then in the laser's frame, the velocity relative to the laser).

uint8 SEARCHING=0   # no confirmed track: looking for the box inside the search region
uint8 TRACKING=1    # a confirmed track, matched in this scan or coasting through an occlusion
uint8 LOST=2        # no match for longer than ~lost_timeout: the pose is stale, do not act on it

Header header
uint8 status
geometry_msgs/Pose2D pose      # box centre x, y [m] and theta [rad] (footprint length direction)
geometry_msgs/Pose2D velocity  # d/dt of pose [m/s, m/s, rad/s], in the same frame
float64[9] covariance          # of (x, y, theta), row-major [m^2, m rad, rad^2]
bool matched                   # a candidate was matched in this scan (false: predicted only)
uint8 faces                    # faces of the matched candidate: 1, 2, or 0 when none
float64 residual               # [m] RMS distance of the matched faces' points to the box sides
