<!-- The controller node: box_pose/box_state in, cmd_vel, push_status and ~markers out; the action
     push_box (point_push/PushBoxAction); services push_to (point_push/PushTo), cancel
     (std_srvs/Trigger), load_table (point_push/LoadTable).
     Parameters: config/controller.yaml. -->
<launch>
  <arg name="table_file" default="$(find point_push)/config/default.table" doc="the feedback table"/>
  <arg name="body_file" default="$(find point_push)/config/box.yaml" doc="the body the table was built for"/>
  <arg name="cmd_vel" default="cmd_vel" doc="the base's velocity topic"/>
  <arg name="law" default="" doc="the pushing law: table, replan or adaptive (empty: config/controller.yaml's)"/>
  <arg name="overlay" default="" doc="optional YAML loaded after config/controller.yaml"/>
  <arg name="map_file" default="" doc="the walls the approach goes round (a world file's walls); empty: config/controller.yaml's"/>
  <arg name="node_name" default="controller"/>

  <node pkg="point_push" type="controller_node" name="$(arg node_name)" output="screen" clear_params="true">
    <rosparam command="load" file="$(find point_push)/config/controller.yaml"/>
    <rosparam if="$(eval overlay != '')" command="load" file="$(arg overlay)"/>
    <param name="table_file" value="$(arg table_file)"/>
    <param name="body_file" value="$(arg body_file)"/>
    <param if="$(eval law != '')" name="law" value="$(arg law)"/>
    <param if="$(eval map_file != '')" name="map_file" value="$(arg map_file)"/>
    <remap from="cmd_vel" to="$(arg cmd_vel)"/>
  </node>
</launch>
