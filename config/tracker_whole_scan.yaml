# An overlay of config/tracker.yaml (box_tracker.launch overlay:=...): the search region covers
# the whole scan. For bags/sim_tracking.bag, whose orbits put the box beside the robot (at +90 deg
# bearing), outside the default region in front of it: replay.launch loads this by default for
# that bag, and tracking_replay.test measures the tracker with it. With the default region, the
# box is tracked only during that bag's approaches and push (about a quarter of its scans).
# Clutter anywhere around the laser can then start a track: on the empty-room bags a box was
# reported in 0.23 % of the scans with this region (README, "The laser box tracker").
search_x_min: -3.0
search_x_max: 3.0
search_y_min: -3.0
search_y_max: 3.0
