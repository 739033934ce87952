cmake_minimum_required(VERSION 3.16)
project(point_push)

# --------------------------------------------------------------------------------------
# Build settings
# --------------------------------------------------------------------------------------
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  message(STATUS "No CMAKE_BUILD_TYPE given: defaulting to Release")
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Warnings for the targets of this package only (not for third-party code).
set(POINT_PUSH_WARNINGS -Wall -Wextra -Wpedantic)

# The repository root with symlinks resolved; tests and benchmarks use it to find config/, test
# data and ../shared. The catkin workspace under build/ reaches the repo through links to its
# entries, so resolve one of them (package.xml), not the package directory itself.
get_filename_component(_point_push_package_xml "${PROJECT_SOURCE_DIR}/package.xml" REALPATH)
get_filename_component(POINT_PUSH_SOURCE_DIR "${_point_push_package_xml}" DIRECTORY)

# --------------------------------------------------------------------------------------
# Dependencies
# --------------------------------------------------------------------------------------
# catkin with the ROS layer's components. ${catkin_INCLUDE_DIRS} goes to the ROS targets
# only (never include_directories()): the core library must not see a ROS header. On Debian
# the ROS headers are in /usr/include, so include paths cannot enforce that on their own;
# the check after the core library does.
find_package(catkin REQUIRED COMPONENTS
  roscpp
  geometry_msgs
  nav_msgs
  std_msgs
  visualization_msgs
  sensor_msgs
  rosgraph_msgs
  tf2
  tf2_msgs
  tf2_ros
  std_srvs
  actionlib
  actionlib_msgs
  message_generation
)
find_package(yaml-cpp REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(benchmark REQUIRED)
# Ipopt (Debian: coinor-libipopt-dev 3.11) has no CMake config, only ipopt.pc. Its
# `--cflags` carry -DHAVE_CSTDDEF, without which IpSmartPtr.hpp stops at
# `#error "don't have header file for stddef"`; the imported target passes it on
# (INTERFACE_COMPILE_OPTIONS).
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
# LAPACK (Debian liblapack-dev, already Ipopt's dependency): the dense KKT solver's Bunch-Kaufman
# factorisation (src/planning/dense_kkt_solver.cpp, dsytf2/dsytrs).
find_package(LAPACK REQUIRED)
# CGAL 5.5 (Debian libcgal-dev), header-only: the feedback table's Delaunay triangulation
# (src/control/feedback_table.cpp). CGAL::CGAL brings GMP and MPFR (the exact fallback of the
# Exact_predicates_inexact_constructions_kernel's filtered predicates) and -frounding-math.
find_package(CGAL 5.5 REQUIRED)
# OMPL (Debian's libompl-dev 1.5): the approach planner's RRT-Connect (src/planning/approach_planner.cpp).
find_package(ompl REQUIRED)
# MuJoCo 2.2 (Debian libmujoco-dev) has neither a CMake config nor a .pc file: the library and
# its headers directly. Used by the simulated world (src/sim/), behind pimpls.
find_library(MUJOCO_LIBRARY NAMES mujoco REQUIRED)
find_path(MUJOCO_INCLUDE_DIR mujoco/mujoco.h REQUIRED)
# OpenCV 4.6 (Debian libopencv-imgproc-dev): bookworm's split packages ship no OpenCVConfig.cmake
# (only the full libopencv-dev does), so its core and imgproc directly: cv::fitLine, the tracker's
# robust face fit (src/perception/box_tracker.cpp).
find_path(OPENCV_INCLUDE_DIR opencv2/imgproc.hpp PATH_SUFFIXES opencv4 REQUIRED)
find_library(OPENCV_CORE_LIBRARY NAMES opencv_core REQUIRED)
find_library(OPENCV_IMGPROC_LIBRARY NAMES opencv_imgproc REQUIRED)
# Ceres Solver 2.1 (Debian libceres-dev, with its CMake config): the friction identification's
# robust least squares and its covariance (src/identify/friction_identification.cpp).
find_package(Ceres 2.1 REQUIRED)

# yaml-cpp 0.7 (bookworm) exports the target `yaml-cpp`, 0.8+ `yaml-cpp::yaml-cpp`.
if(TARGET yaml-cpp::yaml-cpp)
  set(POINT_PUSH_YAML_TARGET yaml-cpp::yaml-cpp)
else()
  set(POINT_PUSH_YAML_TARGET yaml-cpp)
endif()

# --------------------------------------------------------------------------------------
# Messages and services (custom only where no standard one fits; each .srv says why).
# generate_messages() adds the generated headers' directory (devel/include, which holds
# only point_push/<Msg>.h) to every target of this directory, the core's included.
# --------------------------------------------------------------------------------------
add_message_files(FILES BoxState.msg PushStatus.msg)
add_service_files(FILES PlanPush.srv PushTo.srv LoadTable.srv)
add_action_files(FILES PushBox.action)
generate_messages(DEPENDENCIES actionlib_msgs geometry_msgs nav_msgs std_msgs)

catkin_package(
  INCLUDE_DIRS include
  LIBRARIES point_push_mechanics point_push_planning point_push_control point_push_perception point_push_sim point_push_campaign
    point_push_identify point_push_ros
  CATKIN_DEPENDS message_runtime roscpp geometry_msgs nav_msgs std_msgs visualization_msgs
    sensor_msgs rosgraph_msgs tf2 tf2_ros std_srvs actionlib actionlib_msgs
)

# --------------------------------------------------------------------------------------
# Core libraries (no ROS): one per area, each linking only what it uses, so that the link
# graph holds the layering (util <- mechanics <- planning <- control; perception alone;
# sim <- mechanics, perception; identify <- mechanics). point_push_core is all of them, for the
# tools and tests.
# Sources are globbed on purpose (CONFIGURE_DEPENDS re-globs when files come or go), so a
# new .cpp in an area needs no change here.
# --------------------------------------------------------------------------------------
set(POINT_PUSH_AREAS mechanics planning control perception sim campaign identify)
set(POINT_PUSH_CORE_SOURCES)
foreach(_area ${POINT_PUSH_AREAS})
  file(GLOB _sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${_area}/*.cpp)
  if(_area STREQUAL "mechanics")
    # The YAML field readers serve the body file first; they live with it.
    file(GLOB _util CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/util/*.cpp)
    list(APPEND _sources ${_util})
  endif()
  if(NOT _sources)
    message(FATAL_ERROR "point_push_${_area}: no sources found in src/${_area}/")
  endif()
  add_library(point_push_${_area} ${_sources})
  target_include_directories(point_push_${_area} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CATKIN_GLOBAL_INCLUDE_DESTINATION}>
  )
  target_link_libraries(point_push_${_area} PUBLIC Eigen3::Eigen)
  target_compile_options(point_push_${_area} PRIVATE ${POINT_PUSH_WARNINGS})
  # Every symbol an area uses must come from what it links: an undeclared dependency (an Ipopt
  # call from mechanics, say) fails the link instead of being resolved by the executable.
  target_link_options(point_push_${_area} PRIVATE -Wl,--no-undefined)
  list(APPEND POINT_PUSH_CORE_SOURCES ${_sources})
endforeach()
target_link_libraries(point_push_mechanics PUBLIC ${POINT_PUSH_YAML_TARGET})
# PRIVATE: Ipopt is the planner's implementation detail (no Ipopt type in a public header), so
# neither its include path nor -DHAVE_CSTDDEF reaches the planner's users; LAPACK is the dense
# KKT solver's (src/planning/dense_kkt_solver.cpp).
# OMPL is the approach planner's (src/planning/approach_planner.cpp; no OMPL type in its header).
target_link_libraries(point_push_planning PUBLIC point_push_mechanics PRIVATE PkgConfig::IPOPT LAPACK::LAPACK ${OMPL_LIBRARIES})
target_include_directories(point_push_planning SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})
# PRIVATE likewise: CGAL is the feedback table's detail (pimpl; checked below), so -frounding-math
# stays on the control sources.
target_link_libraries(point_push_control PUBLIC point_push_planning point_push_mechanics PRIVATE CGAL::CGAL)
target_link_libraries(point_push_perception PRIVATE ${OPENCV_IMGPROC_LIBRARY} ${OPENCV_CORE_LIBRARY})
target_include_directories(point_push_perception SYSTEM PRIVATE ${OPENCV_INCLUDE_DIR})
target_link_libraries(point_push_sim PUBLIC point_push_mechanics point_push_perception PRIVATE ${MUJOCO_LIBRARY})
target_include_directories(point_push_sim SYSTEM PRIVATE ${MUJOCO_INCLUDE_DIR})
# The physics-world episodes (campaign/episode.h): the controller's pieces in the MuJoCo world.
target_link_libraries(point_push_campaign PUBLIC point_push_control point_push_sim point_push_perception)
# The friction identification: the contact dynamics fitted to a log by Ceres (its detail: no Ceres
# type in the public header).
target_link_libraries(point_push_identify PUBLIC point_push_mechanics PRIVATE Ceres::ceres)
add_library(point_push_core INTERFACE)
foreach(_area ${POINT_PUSH_AREAS})
  target_link_libraries(point_push_core INTERFACE point_push_${_area})
endforeach()

# The layering, checked at configure time: each area's direct links against what it must not
# use (the link options above make the declared links the used ones).
set(_forbidden_mechanics "ompl|IPOPT|ipopt|CGAL|gmp|mpfr|mujoco|LAPACK|lapack|opencv|point_push_(planning|control|perception|sim)|[Cc]eres")
set(_forbidden_planning "CGAL|gmp|mpfr|mujoco|opencv|point_push_(control|perception|sim)|[Cc]eres")
set(_forbidden_control "mujoco|opencv|point_push_(perception|sim)|[Cc]eres")
set(_forbidden_perception "ompl|IPOPT|ipopt|CGAL|gmp|mpfr|mujoco|LAPACK|lapack|point_push_(mechanics|planning|control|sim)|[Cc]eres")
set(_forbidden_sim "ompl|IPOPT|ipopt|CGAL|gmp|mpfr|LAPACK|lapack|point_push_(planning|control)|[Cc]eres")
set(_forbidden_campaign "IPOPT|ipopt|CGAL|gmp|mpfr|mujoco|LAPACK|lapack|opencv|[Cc]eres")
set(_forbidden_identify "ompl|IPOPT|ipopt|CGAL|gmp|mpfr|mujoco|opencv|point_push_(planning|control|perception|sim|campaign)")
foreach(_area ${POINT_PUSH_AREAS})
  get_target_property(_links point_push_${_area} LINK_LIBRARIES)
  foreach(_link ${_links})
    if(_link MATCHES "${_forbidden_${_area}}")
      message(FATAL_ERROR "point_push_${_area} must not link ${_link} (the layering: see the comment above)")
    endif()
  endforeach()
endforeach()

# The core stays ROS-free (doc/design.md): refuse, at configure time, a core source or header
# that includes a ROS header (ros/, rosbag/, tf2_ros/, *_msgs/, our generated
# point_push/<Msg>.h) or the ROS layer (point_push/ros/). Every header of every area, public
# (include/point_push/<area>/) and private (src/<area>/).
file(GLOB POINT_PUSH_CORE_HEADERS CONFIGURE_DEPENDS
  ${PROJECT_SOURCE_DIR}/include/point_push/*/*.h
  ${PROJECT_SOURCE_DIR}/include/point_push/*/*.hpp
  ${PROJECT_SOURCE_DIR}/src/*/*.h
  ${PROJECT_SOURCE_DIR}/src/*/*.hpp
)
list(FILTER POINT_PUSH_CORE_HEADERS EXCLUDE REGEX "/(include/point_push|src)/(ros|tools|nodes)/")
foreach(_file ${POINT_PUSH_CORE_SOURCES} ${POINT_PUSH_CORE_HEADERS})
  file(STRINGS ${_file} _ros_includes REGEX
    "^[ \t]*#[ \t]*include[ \t]*[<\"](ros/|rosbag/|tf2_ros/|tf2/|[A-Za-z0-9_]+_msgs/|point_push/ros/|point_push/[A-Z])")
  if(_ros_includes)
    message(FATAL_ERROR "the core must not include ROS headers: ${_file}: ${_ros_includes}")
  endif()
endforeach()
# Nor may a public header include CGAL (doc/design.md, "Layers": CGAL stays behind a pimpl).
file(GLOB_RECURSE POINT_PUSH_PUBLIC_HEADERS CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/include/point_push/*.h)
foreach(_file ${POINT_PUSH_PUBLIC_HEADERS})
  file(STRINGS ${_file} _cgal_includes REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"]CGAL/")
  if(_cgal_includes)
    message(FATAL_ERROR "public headers must not include CGAL (keep it behind a pimpl): ${_file}: ${_cgal_includes}")
  endif()
endforeach()

# --------------------------------------------------------------------------------------
# ROS layer: one class per node plus the message conversions (src/ros/, a library, so
# tests can use them), and one few-line main per node (src/nodes/<name>_node.cpp ->
# executable <name>_node).
# --------------------------------------------------------------------------------------
file(GLOB POINT_PUSH_ROS_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/ros/*.cpp)
if(NOT POINT_PUSH_ROS_SOURCES)
  message(FATAL_ERROR "point_push_ros: no sources found in src/ros/")
endif()
add_library(point_push_ros ${POINT_PUSH_ROS_SOURCES})
# PRIVATE (catkin_lint: an exported external include path): the nodes and the ROS tests that
# include the layer's headers add ${catkin_INCLUDE_DIRS} themselves.
target_include_directories(point_push_ros SYSTEM PRIVATE ${catkin_INCLUDE_DIRS})
target_link_libraries(point_push_ros PUBLIC point_push_core ${catkin_LIBRARIES})
# The generated service headers (and those of the message packages we use) first.
add_dependencies(point_push_ros ${PROJECT_NAME}_generate_messages_cpp ${catkin_EXPORTED_TARGETS})
target_compile_options(point_push_ros PRIVATE ${POINT_PUSH_WARNINGS})

file(GLOB POINT_PUSH_NODE_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/nodes/*_node.cpp)
set(POINT_PUSH_NODES)
foreach(_src ${POINT_PUSH_NODE_SOURCES})
  get_filename_component(_name ${_src} NAME_WE)
  add_executable(${_name} ${_src})
  target_include_directories(${_name} SYSTEM PRIVATE ${catkin_INCLUDE_DIRS})
  target_link_libraries(${_name} PRIVATE point_push_ros)
  target_compile_options(${_name} PRIVATE ${POINT_PUSH_WARNINGS})
  list(APPEND POINT_PUSH_NODES ${_name})
endforeach()

# --------------------------------------------------------------------------------------
# Command-line tool `point_push` (subcommands simulate, plan, reproduce, ...)
# --------------------------------------------------------------------------------------
file(GLOB POINT_PUSH_TOOL_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/tools/*.cpp)
if(NOT POINT_PUSH_TOOL_SOURCES)
  message(FATAL_ERROR "point_push: no sources found in src/tools/")
endif()

add_executable(point_push ${POINT_PUSH_TOOL_SOURCES})
target_link_libraries(point_push PRIVATE point_push_core)
# `reproduce` draws its figures with scripts/plot_case_study.py (python3-matplotlib); the
# environment variable POINT_PUSH_SCRIPTS_DIR overrides this location for an installed tool.
target_compile_definitions(point_push PRIVATE POINT_PUSH_SCRIPTS_DIR="${POINT_PUSH_SOURCE_DIR}/scripts")
target_compile_options(point_push PRIVATE ${POINT_PUSH_WARNINGS})
# `track` reads LaserScans from a bag with rosbag's C++ API (no master): the tool, not the core,
# sees rosbag and sensor_msgs (a catkin component above: its headers are in ${catkin_INCLUDE_DIRS}).
find_package(rosbag REQUIRED)
# `track --frame` looks the poses up in the bag's tf (tf2's BufferCore, no master; tf2 and
# tf2_msgs are catkin components above).
target_include_directories(point_push SYSTEM PRIVATE ${rosbag_INCLUDE_DIRS} ${catkin_INCLUDE_DIRS})
target_link_libraries(point_push PRIVATE ${rosbag_LIBRARIES} ${tf2_LIBRARIES})
# `identify --bag` reads the tracker's point_push/BoxState (the generated header first) and turns
# quaternions to headings as the nodes do (the ROS layer's conversions).
add_dependencies(point_push ${PROJECT_NAME}_generate_messages_cpp)
target_link_libraries(point_push PRIVATE point_push_ros)

# --------------------------------------------------------------------------------------
# Micro-benchmarks (Google Benchmark): one executable per test/bench/<name>_bench.cpp,
# built with the package (not a test); run them with `make bench`.
# --------------------------------------------------------------------------------------
file(GLOB POINT_PUSH_BENCH_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/test/bench/*_bench.cpp)
foreach(_src ${POINT_PUSH_BENCH_SOURCES})
  get_filename_component(_name ${_src} NAME_WE)
  add_executable(${_name} ${_src})
  target_link_libraries(${_name} PRIVATE point_push_core benchmark::benchmark)
  target_compile_options(${_name} PRIVATE ${POINT_PUSH_WARNINGS})
  target_compile_definitions(${_name} PRIVATE POINT_PUSH_SOURCE_DIR="${POINT_PUSH_SOURCE_DIR}")
endforeach()

# --------------------------------------------------------------------------------------
# Unit tests (gtest): one test per test/core/<name>_test.cpp, target name = <name>_test.
# Debian's catkin finds libgtest-dev through CMake's find_package(GTest) (it does not need
# GTEST_SRC_DIR); gtest_main is linked, so a test file needs no main() (one that defines
# its own main() still works: the archive's main is then not pulled in).
# --------------------------------------------------------------------------------------
if(CATKIN_ENABLE_TESTING)
  file(GLOB POINT_PUSH_TEST_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/test/core/*_test.cpp)
  foreach(_src ${POINT_PUSH_TEST_SOURCES})
    get_filename_component(_name ${_src} NAME_WE)
    catkin_add_gtest(${_name} ${_src} WORKING_DIRECTORY ${POINT_PUSH_SOURCE_DIR})
    if(NOT TARGET ${_name})
      message(FATAL_ERROR "gtest not found: install libgtest-dev (make deps)")
    endif()
    target_link_libraries(${_name} point_push_core GTest::gtest_main)
    target_compile_options(${_name} PRIVATE ${POINT_PUSH_WARNINGS})
    # Tests of the command-line tool run the real binary.
    target_compile_definitions(${_name} PRIVATE POINT_PUSH_SOURCE_DIR="${POINT_PUSH_SOURCE_DIR}"
      POINT_PUSH_CLI="$<TARGET_FILE:point_push>")
    add_dependencies(${_name} point_push)
  endforeach()

  # The dense KKT solver's test calls its MA27 routines, declared in a private header of the core.
  if(TARGET dense_kkt_solver_test)
    target_include_directories(dense_kkt_solver_test PRIVATE ${PROJECT_SOURCE_DIR}/src/planning)
  endif()

  # The box tracker's test replays a real bag (test data beside the repository) through the
  # rosbag C++ API, without a master: only this test target sees rosbag and sensor_msgs (the
  # core does not).
  if(TARGET box_tracker_test)
    target_include_directories(box_tracker_test SYSTEM PRIVATE ${rosbag_INCLUDE_DIRS} ${catkin_INCLUDE_DIRS})
    target_link_libraries(box_tracker_test ${rosbag_LIBRARIES})
  endif()

  # ROS layer tests, test/ros/<name>_test.cpp -> target <name>_test. With a
  # test/ros/<name>.test beside it, a rostest (it starts a master and the nodes that the
  # .test launches; the gtest executable is its test node, with its own main() calling
  # ros::init); with scenario files test/ros/<name>_<scenario>.test instead, one rostest per
  # scenario on the one executable (system_push_*.test); without, a plain gtest of the ROS
  # layer that needs no master (conversions).
  # Both write JUnit XML to the test results directory (see the Makefile's test target).
  find_package(rostest REQUIRED)
  file(GLOB POINT_PUSH_ROS_TEST_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/test/ros/*_test.cpp)
  foreach(_src ${POINT_PUSH_ROS_TEST_SOURCES})
    get_filename_component(_name ${_src} NAME_WE)
    string(REGEX REPLACE "_test$" "" _base ${_name})
    file(GLOB _scenarios RELATIVE ${PROJECT_SOURCE_DIR} CONFIGURE_DEPENDS
      ${PROJECT_SOURCE_DIR}/test/ros/${_base}_*.test)
    if(EXISTS ${PROJECT_SOURCE_DIR}/test/ros/${_base}.test)
      add_rostest_gtest(${_name} test/ros/${_base}.test ${_src})
      if(NOT TARGET ${_name})
        message(FATAL_ERROR "gtest not found: install libgtest-dev (make deps)")
      endif()
      target_link_libraries(${_name} point_push_ros)
    elseif(_scenarios)
      list(POP_FRONT _scenarios _first)
      add_rostest_gtest(${_name} ${_first} ${_src})
      if(NOT TARGET ${_name})
        message(FATAL_ERROR "gtest not found: install libgtest-dev (make deps)")
      endif()
      target_link_libraries(${_name} point_push_ros)
      foreach(_scenario ${_scenarios})
        add_rostest(${_scenario} DEPENDENCIES ${_name})
      endforeach()
    else()
      catkin_add_gtest(${_name} ${_src} WORKING_DIRECTORY ${POINT_PUSH_SOURCE_DIR})
      if(NOT TARGET ${_name})
        message(FATAL_ERROR "gtest not found: install libgtest-dev (make deps)")
      endif()
      target_link_libraries(${_name} point_push_ros GTest::gtest_main)
    endif()
    target_include_directories(${_name} SYSTEM PRIVATE ${catkin_INCLUDE_DIRS})
    target_compile_options(${_name} PRIVATE ${POINT_PUSH_WARNINGS})
    # The nodes a .test launches, or a test runs, are built first.
    add_dependencies(${_name} ${POINT_PUSH_NODES})
    target_compile_definitions(${_name} PRIVATE POINT_PUSH_SOURCE_DIR="${POINT_PUSH_SOURCE_DIR}"
      PLANNER_NODE_EXECUTABLE="$<TARGET_FILE:planner_node>")
  endforeach()

  # The installed package (test/ros/install_test.cpp) in the prefix `catkin_make install` fills:
  # the Makefile's test target installs there before it runs the tests.
  if(TARGET install_test)
    target_compile_definitions(install_test PRIVATE POINT_PUSH_INSTALL_PREFIX="${CMAKE_INSTALL_PREFIX}")
  endif()
endif()

# --------------------------------------------------------------------------------------
# Install
# --------------------------------------------------------------------------------------
install(TARGETS point_push_mechanics point_push_planning point_push_control point_push_perception point_push_sim point_push_campaign
  point_push_identify
  point_push_ros
  ARCHIVE DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  LIBRARY DESTINATION ${CATKIN_PACKAGE_LIB_DESTINATION}
  RUNTIME DESTINATION ${CATKIN_GLOBAL_BIN_DESTINATION}
)
install(TARGETS point_push ${POINT_PUSH_NODES}
  RUNTIME DESTINATION ${CATKIN_PACKAGE_BIN_DESTINATION}
)
# "<dir>/." rather than "<dir>/": in the workspace the package's entries are symlinks to the
# repository's, and install(DIRECTORY <link>/) copies the link itself (onto include/, which the
# generated message headers have already made, it fails: "cannot duplicate symlink"; elsewhere the
# prefix would point into the checkout); "<link>/." is the directory the link points to, whose
# contents are installed.
install(DIRECTORY include/.
  DESTINATION ${CATKIN_GLOBAL_INCLUDE_DESTINATION}
  FILES_MATCHING PATTERN "*.h" PATTERN "*.hpp"
)
install(DIRECTORY launch/. DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/launch)
# The parameter files, the rviz configuration and the default feedback table (controller.launch's
# $(find point_push)/config/default.table).
install(DIRECTORY config/. DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/config)
# The launch-prefix wrapper (end_roslaunch_after.sh) and the CLI's plot scripts, executable.
install(DIRECTORY scripts/. DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/scripts USE_SOURCE_PERMISSIONS)
# The recorded bags: replay.launch plays bags/sim_tracking.bag by default ($(find point_push)).
install(DIRECTORY bags/. DESTINATION ${CATKIN_PACKAGE_SHARE_DESTINATION}/bags)
# catkin_package() installs package.xml from the package directory, where (in the Makefile's
# workspace) it is a symlink to the repository's, and file(INSTALL) copies a link as a link: put
# the file itself in its place, so that the prefix does not depend on the checkout. DESTDIR as
# CMake's own install rules honour it (hence catkin_lint's pragma: an install-time variable, not a
# configure-time one).
#catkin_lint: ignore_once env_var
install(CODE "
  set(_installed \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${CATKIN_PACKAGE_SHARE_DESTINATION}\")
  if(IS_SYMLINK \"\${_installed}/package.xml\")
    file(REMOVE \"\${_installed}/package.xml\")
    file(COPY \"${_point_push_package_xml}\" DESTINATION \"\${_installed}\")
  endif()
")
