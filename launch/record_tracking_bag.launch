<!-- Records bags/sim_tracking.bag: the box seen from 2.5 m to 0.3 m and from every side, then
     approached and pushed, in the simulated world (config/world.yaml, seed 1), by a scripted
     drive (no controller):
       0-2 s      approach from 2.5 m to 2.0 m (robot at (-2.5, 0, 0), box at (0, 0, 0.35))
       2-47 s     turn left-side-on, orbit the box once at 2.0 m (every relative yaw)
       47-56 s    turn back, approach to 1.0 m
       56-92 s    orbit once at 1.0 m
       92-105 s   approach, contact (about 0.3 m from the laser to the box centre) and push 1 m
     Topics: scan, tf, tf_static, ground_truth/box_pose (odom is left out: tf has the robot
     pose, and the bag stays under 5 MB). Run:
       roslaunch point_push record_tracking_bag.launch   (about 25 s at rate_factor 5) -->
<launch>
  <arg name="bag" default="$(find point_push)/bags/sim_tracking.bag"/>
  <arg name="rate_factor" default="5.0"/>

  <param name="/use_sim_time" value="true"/>
  <!-- The run ends with the sim's ~duration: everything is then shut down (and the bag closed) -->
  <node pkg="point_push" type="sim_node" name="sim" output="screen" clear_params="true"
        launch-prefix="$(find point_push)/scripts/end_roslaunch_after.sh">
    <rosparam command="load" file="$(find point_push)/config/sim.yaml"/>
    <param name="world_file" value="$(find point_push)/config/world.yaml"/>
    <param name="body_file" value="$(find point_push)/config/box.yaml"/>
    <param name="rate_factor" value="$(arg rate_factor)"/>
    <param name="duration" value="105.0"/>
    <param name="wait_for_subscribers" value="true"/>
    <param name="odom_rate" value="20.0"/>  <!-- tf and ground truth also at every scan -->
    <rosparam param="robot_start">[-2.5, 0.0, 0.0]</rosparam>
    <rosparam param="box_start">[0.0, 0.0, 0.35]</rosparam>
    <!-- [duration s, v m/s, omega rad/s]; pi/2 turns at 0.6 rad/s take 2.618 s -->
    <rosparam param="script">
      [[2.0, 0.25, 0.0],
       [2.618, 0.0, -0.6],
       [41.888, 0.3, 0.15],
       [2.618, 0.0, 0.6],
       [4.0, 0.25, 0.0],
       [2.618, 0.0, -0.6],
       [31.416, 0.2, 0.2],
       [2.618, 0.0, 0.6],
       [2.5, 0.2, 0.0],
       [12.0, 0.1, 0.0]]
    </rosparam>
  </node>
  <node pkg="rosbag" type="record" name="record" output="screen"
        args="-O $(arg bag) /scan /tf /tf_static /ground_truth/box_pose"/>
</launch>
