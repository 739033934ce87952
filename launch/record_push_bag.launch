<!-- Records a push in the simulated world with the whole system (sim.launch: world, tracker,
     planner, controller, push_goal), from the thesis's start [-0.9, -0.7, 0.5] relative to the
     goal (1.2, 0, 0):
       roslaunch point_push record_push_bag.launch                      # bags/sim_push.bag
       roslaunch point_push record_push_bag.launch disturbed:=true      # bags/sim_push_disturbed.bag
     (disturbed: Fig. 4.8's temporary disturbance at its largest, the +y supports' friction doubled from 9 s to
     13 s, i.e. 2-6 s into the push). Topics: scan, tf, tf_static, ground_truth/box_pose, box_pose,
     box_state, cmd_vel, push_status (for_identify:=true: only what identify reads, compressed).
     The recording ends when push_goal does. point_push identify
     reads such a bag for a body file (its bag option: the box from box_state or
     ground_truth/box_pose, the tip from tf; doc/cli.md, "identify"). -->
<launch>
  <arg name="disturbed" default="false"/>
  <arg name="bag" default="$(eval find('point_push') + '/bags/sim_push' + ('_disturbed' if str(arg('disturbed')).lower() == 'true' else '') + '.bag')"/>
  <arg name="rate_factor" default="1.0"/>
  <arg name="world_body_file" default="" doc="the body the world simulates, if not the controller's (config/hidden_box.yaml)"/>
  <arg name="box_start" default="[0.3, -0.7, 0.5]" doc="box start [x, y, theta] in odom"/>
  <arg name="robot_start" default="[-0.398, -1.081, 0.5]" doc="robot start [x, y, theta] in odom"/>

  <include file="$(find point_push)/launch/sim.launch">
    <arg name="rate_factor" value="$(arg rate_factor)"/>
    <arg name="world_body_file" value="$(arg world_body_file)"/>
    <arg name="box_start" value="$(arg box_start)"/>
    <arg name="robot_start" value="$(arg robot_start)"/>
    <arg name="exit_when_done" value="true"/>
    <arg name="wait_for_subscribers" value="true"/>
    <arg name="friction_disturbance" value="$(eval '[[0, 2.0, 9.0, 13.0], [1, 2.0, 9.0, 13.0]]' if str(arg('disturbed')).lower() == 'true' else '[]')"/>
  </include>
  <arg name="for_identify" default="false" doc="record only what point_push identify reads (tf, tf_static, box_state, ground_truth/box_pose, push_status), LZ4-compressed: a few MB for a 3 min push"/>
  <arg name="topics" value="$(eval '/tf /tf_static /ground_truth/box_pose /box_state /push_status --lz4' if str(arg('for_identify')).lower() == 'true' else '/scan /tf /tf_static /ground_truth/box_pose /box_pose /box_state /cmd_vel /push_status')"/>
  <node pkg="rosbag" type="record" name="record" output="screen" args="-O $(arg bag) $(arg topics)"/>
</launch>
