# An overlay of config/tracker.yaml for the real recordings (../shared/data/real_rectangles/): the
# red RC car's footprint and rounded corners (README there), and the whole scan searched, as
# score_track.py's region. Used by real_tracking_replay.test.
length: 0.444
width: 0.194
corner_radius: 0.057
search_x_min: -6.0
search_x_max: 6.0
search_y_min: -6.0
search_y_max: 6.0
