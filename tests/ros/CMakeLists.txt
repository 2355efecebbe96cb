# The ROS integration test (label "ros"), built only with -DSTWP_BUILD_ROS=ON: stwp-run's
# trace of an office episode, roscore on a free loopback port, stwp_ros_waypoints, and
# ros_integration_test replaying the episode to the node and comparing its subgoals. tests/ros/run.sh installs ROS, configures build-ros and runs ctest -L ros.
if(STWP_BUILD_ROS)
  add_executable(ros_integration_test ros_integration_test.cpp)
  target_compile_options(ros_integration_test PRIVATE ${STWP_WARNINGS})
  target_link_libraries(ros_integration_test PRIVATE stwp_ros_node_core stwp_ros_deps
    GTest::gtest)
  add_test(NAME ros_waypoints_integration
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/integration.sh
      $<TARGET_FILE:stwp_ros_waypoints> $<TARGET_FILE:ros_integration_test>
      $<TARGET_FILE:stwp-run>)
  set_tests_properties(ros_waypoints_integration PROPERTIES LABELS ros TIMEOUT 240)
endif()
stwp_label_tests()
