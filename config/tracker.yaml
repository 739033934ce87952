# The box tracker node (launch/box_tracker.launch): the parameter reference. Loaded privately
# (~name); every parameter is checked at start-up, and the node exits non-zero with a ROS_FATAL
# that names a bad one (wrong type, out of range, unknown name). The values are the core's
# defaults (BoxTrackerParams, include/point_push/perception/box_tracker.h, where they are
# argued): the 0.3 m x 0.3 m box of config/box.yaml seen by a Hokuyo UTM-30LX / URG class scanner
# (range noise about 1 cm) at about 40 Hz.
#
# Topics   scan (sensor_msgs/LaserScan) in: every scan is tracked in its own header.frame_id.
#            A malformed scan (non-finite or inconsistent angle fields, range limits, no ranges,
#            a ranges/angles/intensities count mismatch) is refused with a throttled warning and
#            publishes nothing; single invalid ranges (NaN, +-inf, out of limits) are skipped.
#          box_pose (geometry_msgs/PoseWithCovarianceStamped) out, while TRACKING: the box centre
#            in fixed_frame, z = 0, yaw = theta; covariance x, y, yaw from the filter, 1e6 on
#            z, roll, pitch (not estimated).
#          box_state (point_push/BoxState) out, every accepted scan: SEARCHING / TRACKING / LOST,
#            pose, velocity, covariance (all zero when the status is not TRACKING), matched, faces,
#            residual.
#          ~markers (visualization_msgs/MarkerArray): the footprint, heading and status for rviz;
#            green matched, yellow predicted, red LOST; deleted when the search starts again.
#          Every output has the scan's stamp and frame fixed_frame; box_pose and ~markers are
#          published only when the transform fixed_frame <- laser is known at that stamp. When it
#          is not, a TRACKING box_state comes in the scan's own frame (its header.frame_id: the
#          laser's), with the velocity relative to the laser, and a throttled warning.

# --- the box ------------------------------------------------------------------------------------
# [m] footprint side along theta (the box's heading) and the other side, > 0: config/box.yaml's
# footprint. A square box's theta is only known modulo pi/2.
length: 0.3
width: 0.3
# [m] the true length and width lie within the above +- these, >= 0 and < half the side: 0 is a
# known size; above 0 each track estimates its size from the scans (the fit's prior is the nominal
# size with sigma tolerance / 2) and box_pose is the centre of the estimated rectangle.
length_tolerance: 0.0
width_tolerance: 0.0
# [m] radius of the footprint's rounded corners, >= 0 and < half the shorter side: the faces are
# fitted as a rounded rectangle's and a face may show as short as side - 2 radius. 0: sharp.
corner_radius: 0.0
# [-] in [0, 1]: of the beams that would hit the box, at least this fraction must return from it.
# A beam without a return (+-inf, NaN, out of limits) is unknown, not free space (a dark or shiny
# face gives none: 22 % on a real RC car), but a short fragment amid such beams is not a face.
min_return_fraction: 0.5
# [m] a seen face may be this much longer or shorter than the side it matches, on top of the beam
# spacing at its ends; > 0 and < half the shorter side. 0.04 doubled the false candidates on the
# empty-room bag, the synthetic sweep needs far less.
side_tolerance: 0.03
# [rad] two faces form a corner if their angle is 90 deg within this; in (0, pi/4).
corner_angle_tolerance: 0.25
# [m] every point of a candidate's cluster must lie this close to the fitted box outline, > 0:
# rejects clusters that continue into walls, door frames, furniture. 3 range sigmas.
outline_tolerance: 0.03
# [m] RMS distance of the points to their face lines above which a candidate is refused, > 0.
# A flat face seen with range noise sigma fits to an RMS of about sigma (1 cm); 1.5 sigma.
max_fit_rms: 0.015

# --- segmentation -------------------------------------------------------------------------------
# [rad] Borges-Aldon breakpoint angle lambda, in (0, pi/2): a surface seen at less than this
# incidence is not followed. 10 deg (0.1745 rad) as in Borges & Aldon 2004.
breakpoint_lambda: 0.17453292519943295
# [m] range noise sigma of the scanner, >= 0 (breakpoints add 3 sigma). Hokuyo UTM-30LX: 1 cm.
range_sigma: 0.01
# [m] split-and-merge: a point further than this from its segment's line splits it, > 0 (3 sigma).
split_distance: 0.03
# [-] integer >= 2: a line segment needs at least this many points (fewer cannot tell a face
# from noise).
min_segment_points: 4

# --- search region ------------------------------------------------------------------------------
# [m] only candidates whose centre lies in this rectangle of the scan frame are taken
# (min < max): the workspace in front of the scanner where the box is pushed; clutter outside it
# cannot start a track.
search_x_min: 0.2
search_x_max: 3.0
search_y_min: -1.5
search_y_max: 1.5

# --- track --------------------------------------------------------------------------------------
# [m] a candidate further than this plus 3 sigmas of the predicted position from the prediction
# is not the box, > 0 (the sigmas widen the gate for a fast or briefly unseen target).
gate_distance: 0.15
# [rad] nor one whose theta (modulo the box's symmetry) differs more (+ 3 sigmas), > 0.
gate_angle: 0.35
# [s] without a match for this long the track is LOST (said in one box_state), then SEARCHING
# again; > 0. Until then the pose is predicted through the occlusion (box_state matched false).
lost_timeout: 0.3
# [-] integer >= 1: consecutive gated detections before a new track is reported. 4 (100 ms at
# 40 Hz): the gates that follow targets up to 3 m/s also associate static box-like clutter moving
# past a moving scanner; on the empty-room bag 3 then reported a box in up to 1.8 % of the scans,
# 4 in none.
confirm_detections: 4
# [m/s^2] white-acceleration process noise of x and y, > 0 (constant-velocity model).
accel_sigma: 1.0
# [rad/s^2] likewise for theta, > 0.
angular_accel_sigma: 3.0
# [m] std dev of one scan's fitted centre, > 0 (the range sigma).
measurement_sigma_xy: 0.01
# [rad] std dev of one scan's fitted theta, > 0.
measurement_sigma_theta: 0.02
# [innovation sigmas] >= 0: a heading farther than this from the track's prediction is weighed
# down as by a Huber loss (0: off). A real car at close range gives fits 10-36 deg off for a few
# scans; taken in full they set a false turn rate (doc/perception.md).
heading_huber: 3.0
# [m/s] velocity std dev of a new track, > 0: 1.5 takes targets up to 3 m/s (2 sigma) from their
# second scan on (every gate is gate_distance / gate_angle plus 3 predicted sigmas).
initial_speed_sigma: 1.5
# [rad/s] likewise for theta, > 0.
initial_angular_speed_sigma: 1.0

# --- the node -----------------------------------------------------------------------------------
# Frame of every output (REP 105: odom, or map), not starting with '/'. The scan's own frame comes
# from its header.
fixed_frame: odom
# [s] how long a scan's callback waits for the transform fixed_frame <- laser at the scan's stamp,
# >= 0. The callback blocks meanwhile: 50 ms is two scan periods at 40 Hz, enough for a tf
# publisher slightly behind the laser, and well inside the node's 10-scan queue.
transform_timeout: 0.05
# [s] the laser frame's own motion in fixed_frame (a scanner on a moving robot) is the difference
# of its transforms at the stamp and this much earlier, > 0; it is added to the box's velocity
# relative to the laser. 50 ms: a few periods of a 50-100 Hz odometry tf (shorter differences its
# noise), short enough that a turning robot's error (interval/2 times the acceleration) is small.
frame_velocity_interval: 0.05
# [s] rviz drops a marker not refreshed for this long (0: never), >= 0: a box is not left drawn
# when the scans stop. 0.5 s: 20 scan periods at 40 Hz.
marker_lifetime: 0.5
