<!-- The whole pusher in the simulated world: the sim node (MuJoCo world, simulated Hokuyo), the box
     tracker (the only source of the box pose), the planner, the controller with the feedback
     table, and (push:=true) a push_goal client that sends the goal once the box is tracked and
     reports the outcome. Default: the thesis's start [-0.9, -0.7, 0.5] relative to the goal.
       roslaunch point_push sim.launch rviz:=true
       roslaunch point_push sim.launch goal_x:=1.2 goal_y:=0.0 goal_theta:=0.0 -->
<launch>
  <arg name="law" default="" doc="the pushing law: table, replan or adaptive (empty: config/controller.yaml's)"/>
  <arg name="rviz" default="false" doc="open rviz with config/point_push.rviz"/>
  <arg name="goal_x" default="1.2" doc="box goal [m] in odom"/>
  <arg name="goal_y" default="0.0"/>
  <arg name="goal_theta" default="0.0" doc="[rad]"/>
  <arg name="box_start" default="[0.3, -0.7, 0.5]" doc="box start [x, y, theta] in odom"/>
  <arg name="robot_start" default="[-0.398, -1.081, 0.5]"
       doc="robot start in odom (default: 0.3 m behind the pre-contact pose of the default box start)"/>
  <arg name="friction_disturbance" default="[]" doc="[[support, scale, t_start, t_end], ...] (config/sim.yaml)"/>
  <arg name="box_knocks" default="[]" doc="[[after, dx, dy, turn], ...]: the box knocked aside once the tip has touched it for after s"/>
  <arg name="controller_overlay" default="" doc="optional YAML loaded after config/controller.yaml"/>
  <arg name="episode_seed" default="-1" doc="&gt;= 0: the campaign episode of this seed (starts, hidden body, disturbance; use world_file:=config/campaign_world.yaml)"/>
  <arg name="episode" default="0" doc="the episode's index"/>
  <arg name="rate_factor" default="1.0" doc="simulated seconds per wall second"/>
  <arg name="push" default="true" doc="send the goal (push_goal node) and report the outcome"/>
  <arg name="exit_when_done" default="false"
       doc="shut everything down when push_goal ends (make demo), as Ctrl-C does: quietly, with no
            REQUIRED-process banner (scripts/end_roslaunch_after.sh)"/>
  <arg name="out_dir" default="" doc="push_goal writes paths.csv and outcome.json here"/>
  <arg name="wait_for_subscribers" default="false" doc="the sim waits for a scan subscriber (rosbag record) before t = 0"/>
  <arg name="world_file" default="$(find point_push)/config/world.yaml"/>
  <arg name="body_file" default="$(find point_push)/config/box.yaml"/>
  <arg name="world_body_file" default="" doc="the body the world simulates, if not body_file's (config/hidden_box.yaml)"/>

  <param name="/use_sim_time" value="true"/>
  <node pkg="point_push" type="sim_node" name="sim" output="screen" clear_params="true">
    <rosparam command="load" file="$(find point_push)/config/sim.yaml"/>
    <param name="world_file" value="$(arg world_file)"/>
    <param name="body_file" value="$(arg body_file)"/>
    <param name="world_body_file" value="$(arg world_body_file)"/>
    <param name="rate_factor" value="$(arg rate_factor)"/>
    <param name="wait_for_subscribers" value="$(arg wait_for_subscribers)"/>
    <rosparam param="robot_start" subst_value="true">$(arg robot_start)</rosparam>
    <rosparam param="box_start" subst_value="true">$(arg box_start)</rosparam>
    <rosparam param="friction_disturbance" subst_value="true">$(arg friction_disturbance)</rosparam>
    <rosparam param="box_knocks" subst_value="true">$(arg box_knocks)</rosparam>
    <param name="episode_seed" value="$(arg episode_seed)"/>
    <param name="episode" value="$(arg episode)"/>
  </node>
  <include file="$(find point_push)/launch/box_tracker.launch"/>
  <include file="$(find point_push)/launch/planner.launch">
    <arg name="body_file" value="$(arg body_file)"/>
  </include>
  <include file="$(find point_push)/launch/controller.launch">
    <arg name="law" value="$(arg law)"/>
    <arg name="body_file" value="$(arg body_file)"/>
    <arg name="map_file" value="$(arg world_file)"/>
    <arg name="overlay" value="$(arg controller_overlay)"/>
  </include>
  <node if="$(arg push)" pkg="point_push" type="push_goal_node" name="push_goal" output="screen"
        launch-prefix="$(eval find('point_push') + '/scripts/end_roslaunch_after.sh' if exit_when_done else '')">
    <rosparam param="goal" subst_value="true">[$(arg goal_x), $(arg goal_y), $(arg goal_theta)]</rosparam>
    <param name="out_dir" value="$(arg out_dir)"/>
  </node>
  <node if="$(arg rviz)" pkg="rviz" type="rviz" name="rviz" args="-d $(find point_push)/config/point_push.rviz"/>
</launch>
