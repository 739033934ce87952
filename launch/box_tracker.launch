<!-- The box tracker node: scan (sensor_msgs/LaserScan) in; box_pose
     (geometry_msgs/PoseWithCovarianceStamped), box_state (point_push/BoxState) and ~markers
     (visualization_msgs/MarkerArray) out. Parameters: config/tracker.yaml. -->
<launch>
  <arg name="scan" default="scan" doc="the sensor_msgs/LaserScan topic the tracker reads"/>
  <arg name="fixed_frame" default="odom"
       doc="frame of the outputs (REP 105: odom or map); tf must connect it to the scans' frame"/>
  <arg name="overlay" default=""
       doc="optional YAML loaded after config/tracker.yaml, overriding any of its parameters
            (e.g. another box's length and width)"/>
  <arg name="node_name" default="box_tracker"/>

  <node pkg="point_push" type="box_tracker_node" name="$(arg node_name)" output="screen"
        clear_params="true">
    <rosparam command="load" file="$(find point_push)/config/tracker.yaml"/>
    <rosparam if="$(eval overlay != '')" command="load" file="$(arg overlay)"/>
    <param name="fixed_frame" value="$(arg fixed_frame)"/>
    <remap from="scan" to="$(arg scan)"/>
  </node>
</launch>
