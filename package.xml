<?xml version="1.0"?>
<?xml-model href="http://download.ros.org/schema/package_format3.xsd" schematypens="http://www.w3.org/2001/XMLSchema"?>
<package format="3">
  <name>point_push</name>
  <version>0.1.0</version>
  <description>
    Pushing a box at a single contact point with constant velocity using a round
    mobile robot: sliding-body mechanics, time-optimal planning, a feedback table,
    perception and simulation (core library without ROS), plus ROS nodes and a CLI.
  </description>

  <maintainer email="dev@point-push.invalid">point_push developers</maintainer>
  <license>BSD</license>

  <buildtool_depend>catkin</buildtool_depend>

  <!-- core library -->
  <depend>yaml-cpp</depend>
  <build_depend>eigen</build_depend>
  <build_export_depend>eigen</build_export_depend>
  <!-- the planner's NLP solver, Ipopt 3.11. rosdep has no `ipopt` key; `coinor-libipopt-dev`
       is the rosdistro key (it names the Debian/Ubuntu package; ethz-adrl/ifopt uses it too).
       Linked privately into the core, so not a build_export_depend. -->
  <build_depend>coinor-libipopt-dev</build_depend>
  <exec_depend>coinor-libipopt-dev</exec_depend>
  <!-- LAPACK for the planner's dense KKT solver (rosdep key `lapack`), linked privately. -->
  <depend>lapack</depend>
  <!-- the feedback table's Delaunay triangulation: CGAL (rosdep key libcgal-dev; header-only,
       brings GMP and MPFR). Private to the core (pimpl), so not a build_export_depend; the
       core links GMP and MPFR, hence the exec_depend. -->
  <build_depend>libcgal-dev</build_depend>
  <exec_depend>libcgal-dev</exec_depend>
  <!-- OMPL (rosdep key ompl; Debian libompl-dev): the approach planner's RRT-Connect, private to the core as CGAL is. -->
  <build_depend>ompl</build_depend>
  <exec_depend>ompl</exec_depend>
  <depend>rosbag</depend>
  <depend>sensor_msgs</depend>
  <!-- the simulated world: MuJoCo 2.2 (Debian libmujoco-dev) -->
  <depend>libmujoco-dev</depend>
  <!-- OpenCV's imgproc (cv::fitLine in the tracker), linked privately into the core. -->
  <build_depend>libopencv-imgproc-dev</build_depend>
  <exec_depend>libopencv-imgproc-dev</exec_depend>
  <!-- Ceres Solver 2.1 (identify's least squares); private to the core, hence no
       build_export_depend. -->
  <build_depend>libceres-dev</build_depend>
  <exec_depend>libceres-dev</exec_depend>

  <!-- ROS layer (src/ros/, src/nodes/): the nodes, the PlanPush service -->
  <build_depend>message_generation</build_depend>
  <exec_depend>message_runtime</exec_depend>
  <build_export_depend>message_runtime</build_export_depend>
  <depend>roscpp</depend>
  <depend>std_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>rosgraph_msgs</depend>
  <depend>tf2</depend>
  <depend>tf2_ros</depend>
  <!-- point_push track, its frame option: the tf of a bag (tf2_msgs/TFMessage) -->
  <depend>tf2_msgs</depend>
  <depend>std_srvs</depend>
  <!-- the push_box action (controller node server, push_goal client) -->
  <depend>actionlib</depend>
  <depend>actionlib_msgs</depend>
  <!-- launch/*.launch use $(find ...) and $(eval ...) -->
  <exec_depend>roslaunch</exec_depend>
  <!-- rviz:=true of sim.launch, robot.launch and replay.launch -->
  <exec_depend>rviz</exec_depend>

  <!-- plotting scripts / figures of the CLI -->
  <exec_depend>python3-matplotlib</exec_depend>
  <exec_depend>python3-numpy</exec_depend>
  <exec_depend>python3-yaml</exec_depend>

  <!-- unit tests (test/core) and micro-benchmarks (test/bench); the benchmarks are
       built with the package (not only when testing), hence also a build_depend -->
  <build_depend>benchmark</build_depend>
  <test_depend>gtest</test_depend>
  <!-- format_test: clang-format checks the sources (a dry run that fails on a change) -->
  <test_depend>clang-format</test_depend>
  <!-- test/ros/*.test -->
  <test_depend>rostest</test_depend>
  <!-- `point_push track` and the box tracker test read bags through the rosbag C++ API (no master) -->
  <test_depend>benchmark</test_depend>
</package>
