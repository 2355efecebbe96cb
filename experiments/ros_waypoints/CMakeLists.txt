# stwp_ros_waypoints: the ROS 1 bridge (only with -DSTWP_BUILD_ROS=ON). node_core.cpp is the
# ROS-free half (tested without ROS by tests/experiments/ros_node_core_test.cpp); ros_node.cpp
# is the roscpp shell.
if(STWP_BUILD_ROS)
  # The arms come from the main experiment's library (planners.cpp), as in stwp-experiment.
  include(${CMAKE_SOURCE_DIR}/experiments/main/library.cmake)
  add_library(stwp_ros_node_core STATIC node_core.cpp)
  target_compile_options(stwp_ros_node_core PRIVATE ${STWP_WARNINGS})
  target_include_directories(stwp_ros_node_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(stwp_ros_node_core PUBLIC stwp_experiment)
  stwp_add_executable(stwp_ros_waypoints SOURCES ros_node.cpp
    DEPS stwp_ros_node_core stwp_ros_deps)
endif()
