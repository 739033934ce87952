<!-- The box tracker on a recorded bag, with the bag's clock (use_sim_time); rviz on request.
       roslaunch point_push replay.launch
       roslaunch point_push replay.launch bag:=my_run.bag rate:=0.5 rviz:=true
     When the bag has been played, everything ends (exit_at_end) and the tracker prints what it
     made of the scans ("box_tracker: N scans, R refused; a pose in odom for M, ...").
     The default bag, bags/sim_tracking.bag (bags/README.md), orbits the box: the box is then
     beside the robot, outside the tracker's default search region in front of it, so for that
     bag the overlay defaults to config/tracker_whole_scan.yaml (the search region the whole scan,
     as in test/ros/tracking_replay.test: 1031 of its 1050 scans give a pose, about a quarter
     with whole_scan:=false, the default region). Any other bag gets config/tracker.yaml as it is
     unless whole_scan:=true or overlay:= says otherwise.
     That bag has scan, tf, tf_static and ground_truth/box_pose; no odom and no sim markers
     (their rviz displays stay empty). A bag of a real robot needs at least scan and tf. -->
<launch>
  <arg name="bag" default="$(find point_push)/bags/sim_tracking.bag" doc="the bag to play"/>
  <arg name="rate" default="1.0" doc="playback speed factor"/>
  <arg name="delay" default="2.0" doc="[s] wall time before playing, for the tracker to subscribe"/>
  <arg name="scan" default="scan" doc="the bag's sensor_msgs/LaserScan topic"/>
  <arg name="whole_scan" default="$(eval arg('bag').endswith('sim_tracking.bag'))"
       doc="search the whole scan for the box (config/tracker_whole_scan.yaml); default: true for
            bags/sim_tracking.bag, false for any other bag"/>
  <arg name="overlay"
       default="$(eval find('point_push') + '/config/tracker_whole_scan.yaml' if whole_scan else '')"
       doc="optional YAML over config/tracker.yaml, instead of the whole-scan one (see above)"/>
  <arg name="rviz" default="false" doc="open rviz with config/point_push.rviz (needs a display)"/>
  <arg name="exit_at_end" default="true"
       doc="end every node when the bag has been played (false: the tracker and rviz stay up)"/>

  <param name="/use_sim_time" value="true"/>
  <node pkg="rosbag" type="play" name="play" output="screen"
        args="--clock -r $(arg rate) -d $(arg delay) $(arg bag)"
        launch-prefix="$(eval find('point_push') + '/scripts/end_roslaunch_after.sh' if exit_at_end else '')"/>
  <include file="$(find point_push)/launch/box_tracker.launch">
    <arg name="scan" value="$(arg scan)"/>
    <arg name="overlay" value="$(arg overlay)"/>
  </include>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find point_push)/config/point_push.rviz"/>
</launch>
