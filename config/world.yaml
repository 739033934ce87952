# The simulated world (sim node, `point_push world-bench`, the world tests): a MuJoCo 2.2 world of
# the body YAML's box (config/box.yaml), a Turtlebot-style round robot with a simulated Hokuyo,
# and walls. Every field is optional (the value shown is the default) except where marked;
# unknown fields are an error (typos are caught). Frames: the world frame is odom (REP 105).

timestep: 0.001   # [s] MuJoCo step, (0, 0.005]; the contacts' solref is 4 ms (>= 2 steps)
seed: 1           # the laser noise's seed: the same seed gives the same scans

robot:                    # a Turtlebot 2 (Kobuki base)
  start: [0.0, 0.0, 0.0]  # [m, m, rad] base_link in odom at t = 0
  radius: 0.165           # [m] bumper radius
  mass: 6.3               # [kg] base, plates and laser
  contact_friction: 0.5   # [-] mu_c between bumper and box (atan 0.5 = 0.46 rad ~ the 0.45 rad cone)
  max_linear: 0.7         # [m/s] commands are clamped to these ...
  max_angular: 3.14       # [rad/s]
  max_linear_accel: 1.0   # [m/s^2] ... and the wheel servos' reference ramps at these
  max_angular_accel: 5.0  # [rad/s^2]
  max_force: 50.0         # [N] wheel traction along the heading (about 0.8 m g)
  max_lateral_force: 50.0 # [N] wheel side grip (the non-holonomic constraint)
  max_torque: 8.0         # [N m] about the vertical axis
  servo_time_constant: 0.01  # [s] PI wheel servos (proportional gain m / tau, integral time 5 tau)
  # The pushing implement (thesis Sec. 3.3.2): a round tip ahead of the bumper, at the box's
  # centre-of-mass height. The bumper itself (radius ~ half the box face) would roll the contact
  # along the face by radius x (change of relative heading): the pushing angle could not be held.
  pusher_x: 0.215         # [m] tip centre ahead of the robot centre (5 cm past the bumper)
  pusher_radius: 0.01     # [m]
  # The tip's mount: spring-dampers along the rod and vertically (pusher_stiffness 0: the tip fixed
  # to the base). Rigid, the tip hammers the box at ~100 Hz and, held vertically while the box
  # stands on four stiff supports, carries a vertical friction force that uses up the friction
  # cone: the contact slides where Coulomb's law says it sticks (doc/simulation.md).
  pusher_stiffness: 2000.0          # [N/m] >= 0, along the rod (3 mm under a 6 N push)
  pusher_damping: 40.0              # [N s/m] > 0 (with a compliant tip, as the next three)
  pusher_vertical_stiffness: 100.0  # [N/m] the tip's weight is pre-loaded
  pusher_vertical_damping: 2.0      # [N s/m]
  pusher_mass: 0.05                 # [kg] the tip and its share of the rod

laser:
  model: urg-04lx         # preset: urg-04lx (682 beams, 240 deg, 10 Hz, 0.02-5.6 m) or utm-30lx
                          # (1081 beams, 270 deg, 40 Hz, 0.1-30 m); the fields below override it
  mount: [0.0, 0.0, 0.1, 0.0]  # [m, m, m, rad] x, y, z, yaw of the laser in base_link; z must be
                               # below box.height, or the laser sees over the box
  # beams: 682
  # fov: 4.18879          # [rad] first to last beam
  # rate: 10.0            # [Hz]
  # range_min: 0.02       # [m]
  # range_max: 5.6        # [m]
  # sweep: false          # true: beams one after the other over one mirror turn per scan, stamped
                          # at the first (doc/perception.md, "The laser's sweep and the de-skew")
  noise_sigma: 0.003      # [m] Gaussian range noise: sigma = noise_sigma + noise_sigma_per_m * r
  noise_sigma_per_m: 0.00075  # [m/m] (real URG bags: about 3-6 mm at 1-4 m)
  bias_sigma: 0.002       # [m] fixed per-surface bias, drawn once per surface
  quantization: 0.001     # [m] Hokuyos report whole millimetres
  dropout_probability: 0.002  # [-] a beam returns NaN (REP 117: measurement error)
  mixed_pixel_jump: 0.05  # [m] a jump this large between neighbouring beams is a depth edge ...
  mixed_pixel_probability: 0.5  # [-] ... where one of the two beams reports a range in between

box:                      # the body itself (mass, inertia, supports, contact) is the body YAML's
  start: [0.8, 0.0, 0.0]  # [m, m, rad] body frame in odom at t = 0
  height: 0.2             # [m] top of the shell the laser and the robot see (it starts 3 mm up)
  com_height: 0.015       # [m] height of the centre of mass (and of the bumper's push); low, since
                          # the planar model has no load transfer between the supports
  support_radius: 0.005   # [m] the spheres standing for the support points
  wall_friction: 0.5      # [-] box and robot against the walls

# Walls and obstacles: fixed boxes on the floor. A 6 m x 6 m room around the origin.
walls:
  - {center: [0.0, 3.05], size: [6.2, 0.1], yaw: 0.0, height: 0.5}
  - {center: [0.0, -3.05], size: [6.2, 0.1], yaw: 0.0, height: 0.5}
  - {center: [3.05, 0.0], size: [0.1, 6.0], yaw: 0.0, height: 0.5}
  - {center: [-3.05, 0.0], size: [0.1, 6.0], yaw: 0.0, height: 0.5}
