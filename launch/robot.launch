<!-- The pusher on a real Turtlebot (no simulator): the box tracker on the robot's laser, the
     planner, the controller with the feedback table, and (push:=true) a push_goal client that
     sends the goal once the box is tracked and reports the outcome.

     Prerequisites, started separately:
       - the base's driver, publishing tf odom -> base_link (REP 105) and taking the controller's
         geometry_msgs/Twist on its velocity topic:
           turtlebot2 (Kobuki): roslaunch turtlebot_bringup minimal.launch  (mobile_base/commands/velocity)
           turtlebot3:          roslaunch turtlebot3_bringup turtlebot3_robot.launch  (cmd_vel)
         A base whose robot frame is not base_link: set base_frame in controller_overlay.
       - the laser driver, publishing sensor_msgs/LaserScan on $(arg scan) in frame $(arg laser_frame),
         e.g. `rosrun urg_node urg_node` (Hokuyo URG; frame "laser"), or start_laser:=true to have
         this file start urg_node (Debian has no urg_node package: it must be installed from source).
       - the laser's mount: by default this file publishes base_link -> laser as a static tf from
         laser_x/y/z/yaw (config/world.yaml's simulated mount by default) with this package's
         static_frames node; publish_laser_tf:=false when the robot's URDF (robot_state_publisher)
         already does.
     This file starts no hardware driver unless start_laser:=true: without one, the tracker, the
     planner and the controller start and wait for scans and tf (test/ros/robot_launch.test).
     The laser must be mounted below the box's top (the tracker fits the box's faces).
       roslaunch point_push robot.launch base:=turtlebot3 laser_x:=0.05 laser_z:=0.12
       roslaunch point_push robot.launch push:=true goal_x:=1.0 goal_y:=0.3 goal_theta:=0.0 rviz:=true -->
<launch>
  <arg name="law" default="" doc="the pushing law: table, replan or adaptive (empty: config/controller.yaml's)"/>
  <arg name="base" default="turtlebot2" doc="turtlebot2 | turtlebot3: chooses the velocity topic"/>
  <!-- An unknown base stops roslaunch here ("... base must be turtlebot2 or turtlebot3 ...")
       instead of publishing on a topic nothing reads. -->
  <arg name="cmd_vel" doc="the base's velocity topic (default: the one for $(arg base))"
       default="$(eval {'turtlebot2': 'mobile_base/commands/velocity', 'turtlebot3': 'cmd_vel'}.get(base)
                       or arg('base must be turtlebot2 or turtlebot3, not ' + base))"/>
  <arg name="scan" default="scan" doc="the laser's sensor_msgs/LaserScan topic"/>
  <arg name="start_laser" default="false" doc="start urg_node (it must be installed) on $(arg scan)"/>
  <arg name="laser_frame" default="laser" doc="the scans' frame_id (urg_node's default: laser)"/>
  <arg name="publish_laser_tf" default="true" doc="publish the static tf base_link -> laser_frame"/>
  <arg name="laser_x" default="0.0" doc="[m] laser in base_link"/>
  <arg name="laser_y" default="0.0" doc="[m]"/>
  <arg name="laser_z" default="0.1" doc="[m] below the box's top"/>
  <arg name="laser_yaw" default="0.0" doc="[rad]"/>
  <arg name="push" default="false" doc="send the goal (push_goal node) and report the outcome"/>
  <arg name="goal_x" default="1.2" doc="box goal [m] in odom"/>
  <arg name="goal_y" default="0.0"/>
  <arg name="goal_theta" default="0.0" doc="[rad]"/>
  <arg name="out_dir" default="" doc="push_goal writes paths.csv and outcome.json here"/>
  <arg name="rviz" default="false" doc="open rviz with config/point_push.rviz"/>
  <arg name="body_file" default="$(find point_push)/config/box.yaml" doc="the box being pushed"/>
  <arg name="table_file" default="$(find point_push)/config/default.table"
       doc="the feedback table, built for body_file"/>
  <arg name="tracker_overlay" default="" doc="optional YAML over config/tracker.yaml (box size, search region)"/>
  <arg name="controller_overlay" default="" doc="optional YAML over config/controller.yaml (base_frame, limits)"/>

  <param name="/use_sim_time" value="false"/>

  <node if="$(arg start_laser)" pkg="urg_node" type="urg_node" name="urg_node" output="screen">
    <param name="frame_id" value="$(arg laser_frame)"/>
    <remap from="scan" to="$(arg scan)"/>
  </node>
  <!-- Our static_frames node, not tf2_ros's static_transform_publisher: Debian does not package
       that one. Each transform: the child's pose in the parent, [x, y, z, yaw, pitch, roll]
       [m, rad] (include/point_push/ros/static_frames_node.h). -->
  <node if="$(arg publish_laser_tf)" pkg="point_push" type="static_frames_node" name="laser_tf" output="screen"
        clear_params="true">
    <rosparam param="transforms" subst_value="true">
      [{parent: base_link, child: $(arg laser_frame),
        pose: [$(arg laser_x), $(arg laser_y), $(arg laser_z), $(arg laser_yaw), 0.0, 0.0]}]
    </rosparam>
  </node>

  <include file="$(find point_push)/launch/box_tracker.launch">
    <arg name="scan" value="$(arg scan)"/>
    <arg name="overlay" value="$(arg tracker_overlay)"/>
  </include>
  <include file="$(find point_push)/launch/planner.launch">
    <arg name="body_file" value="$(arg body_file)"/>
  </include>
  <include file="$(find point_push)/launch/controller.launch">
    <arg name="law" value="$(arg law)"/>
    <arg name="body_file" value="$(arg body_file)"/>
    <arg name="table_file" value="$(arg table_file)"/>
    <arg name="cmd_vel" value="$(arg cmd_vel)"/>
    <arg name="overlay" value="$(arg controller_overlay)"/>
  </include>
  <node if="$(arg push)" pkg="point_push" type="push_goal_node" name="push_goal" output="screen">
    <rosparam param="goal" subst_value="true">[$(arg goal_x), $(arg goal_y), $(arg goal_theta)]</rosparam>
    <param name="out_dir" value="$(arg out_dir)"/>
  </node>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find point_push)/config/point_push.rviz"/>
</launch>
