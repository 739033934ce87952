<!-- The simulated world alone (sim node): /clock, scan, odom, tf, ground_truth/box_pose, ~markers;
     it drives on cmd_vel. Parameters: config/sim.yaml; the world: config/world.yaml. Every other
     node must run with use_sim_time (set here). -->
<launch>
  <arg name="world_file" default="$(find point_push)/config/world.yaml" doc="the world YAML"/>
  <arg name="body_file" default="$(find point_push)/config/box.yaml" doc="the body YAML"/>
  <arg name="rate_factor" default="1.0" doc="simulated seconds per wall second (0: unpaced)"/>
  <arg name="overlay" default="" doc="optional YAML loaded after config/sim.yaml"/>
  <arg name="node_name" default="sim"/>

  <param name="/use_sim_time" value="true"/>
  <node pkg="point_push" type="sim_node" name="$(arg node_name)" output="screen" clear_params="true">
    <rosparam command="load" file="$(find point_push)/config/sim.yaml"/>
    <rosparam if="$(eval overlay != '')" command="load" file="$(arg overlay)"/>
    <param name="world_file" value="$(arg world_file)"/>
    <param name="body_file" value="$(arg body_file)"/>
    <param name="rate_factor" value="$(arg rate_factor)"/>
  </node>
</launch>
