# stwp_ros_waypoints: the ROS 1 bridge (only with -DSTWP_BUILD_ROS=ON). node_core.cpp is the
# ROS-free half (tested without ROS by tests/experiments/ros_node_core_test.cpp); ros_node.cpp
# is the roscpp shell.
if(STWP_BUILD_ROS)
  set(STWP_MAIN_EXPERIMENT_DIR ${CMAKE_SOURCE_DIR}/experiments/main)
  add_library(stwp_ros_node_core STATIC node_core.cpp ${STWP_MAIN_EXPERIMENT_DIR}/planners.cpp)
  target_compile_options(stwp_ros_node_core PRIVATE ${STWP_WARNINGS})
  target_include_directories(stwp_ros_node_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
    ${STWP_MAIN_EXPERIMENT_DIR})
  target_link_libraries(stwp_ros_node_core PUBLIC stwp::stwp)
  stwp_add_executable(stwp_ros_waypoints SOURCES ros_node.cpp
    DEPS stwp_ros_node_core stwp_ros_deps)
endif()
