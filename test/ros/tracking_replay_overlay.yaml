# tracking_replay.test: the search region covers the whole scan (the bag orbits the box, which is
# then at +90 deg bearing, outside the default region in front of the robot).
search_x_min: -3.0
search_x_max: 3.0
search_y_min: -3.0
search_y_max: 3.0
