<?xml version="1.0"?>
<!-- The ROS 1 package stwp_ros: roslaunch and rosrun find stwp_ros_waypoints by it. stwp is
     built with plain CMake (-DSTWP_BUILD_ROS=ON), not by catkin; this package only names the
     built node. Make it with experiments/ros_waypoints/make_package.sh (docs/ros.md). -->
<package format="2">
  <name>stwp_ros</name>
  <version>0.1.0</version>
  <description>
    stwp's waypoint generators (ST-WP, SH-WP, SUB-WP, goal-only) as the ROS 1 node
    stwp_ros_waypoints, in place of arena-rosnav's plan manager: map, odometry, goal and
    obstacle markers in; subgoal, global plan, mid-term plan, landmarks, obstacle
    predictions and diagnostics out.
  </description>
  <maintainer email="maintainers@stwp.invalid">stwp maintainers</maintainer>
  <license>unspecified</license>
  <exec_depend>roscpp</exec_depend>
  <exec_depend>std_msgs</exec_depend>
  <exec_depend>geometry_msgs</exec_depend>
  <exec_depend>nav_msgs</exec_depend>
  <exec_depend>visualization_msgs</exec_depend>
  <exec_depend>diagnostic_msgs</exec_depend>
  <export>
    <build_type>cmake</build_type>
  </export>
</package>
