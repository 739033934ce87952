<!-- The box tracker on a recorded bag, with the bag's clock (use_sim_time), and rviz.
       roslaunch point_push replay.launch
       roslaunch point_push replay.launch bag:=my_run.bag rate:=0.5 rviz:=false
     The default bag, bags/sim_tracking.bag (bags/README.md), orbits the box: the box is then
     beside the robot, outside the tracker's default search region in front of it, so it is tracked
     only during the approaches and the push. To see it from every side, widen the region:
       roslaunch point_push replay.launch overlay:=$(rospack find point_push)/test/ros/tracking_replay_overlay.yaml
     That bag has scan, tf, tf_static and ground_truth/box_pose; no odom and no sim markers
     (their rviz displays stay empty). A bag of a real robot needs at least scan and tf. -->
<launch>
  <arg name="bag" default="$(find point_push)/bags/sim_tracking.bag" doc="the bag to play"/>
  <arg name="rate" default="1.0" doc="playback speed factor"/>
  <arg name="delay" default="2.0" doc="[s] wall time before playing, for the tracker to subscribe"/>
  <arg name="scan" default="scan" doc="the bag's sensor_msgs/LaserScan topic"/>
  <arg name="overlay" default="" doc="optional YAML over config/tracker.yaml (see above)"/>
  <arg name="rviz" default="true" doc="open rviz with config/point_push.rviz"/>

  <param name="/use_sim_time" value="true"/>
  <node pkg="rosbag" type="play" name="play" output="screen"
        args="--clock -r $(arg rate) -d $(arg delay) $(arg bag)"/>
  <include file="$(find point_push)/launch/box_tracker.launch">
    <arg name="scan" value="$(arg scan)"/>
    <arg name="overlay" value="$(arg overlay)"/>
  </include>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find point_push)/config/point_push.rviz"/>
</launch>
