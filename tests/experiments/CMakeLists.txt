# Tests of the experiment code (experiments/main), compiled from its sources without main.cpp.
set(STWP_MAIN_EXPERIMENT_DIR ${CMAKE_SOURCE_DIR}/experiments/main)
stwp_add_test(experiments_main_experiment_test main_experiment_test.cpp
  stwp::stwp nlohmann_json::nlohmann_json Threads::Threads)
target_sources(experiments_main_experiment_test PRIVATE
  ${STWP_MAIN_EXPERIMENT_DIR}/experiment.cpp ${STWP_MAIN_EXPERIMENT_DIR}/report.cpp
  ${STWP_MAIN_EXPERIMENT_DIR}/planners.cpp)
target_include_directories(experiments_main_experiment_test PRIVATE ${STWP_MAIN_EXPERIMENT_DIR})
# The whole stack on the office map with 0 obstacles (no experiment sources needed).
stwp_add_test(experiments_zero_obstacle_test zero_obstacle_test.cpp stwp::stwp)
stwp_add_test(experiments_experiment_runs_test experiment_runs_test.cpp
  stwp::stwp nlohmann_json::nlohmann_json Threads::Threads)
target_sources(experiments_experiment_runs_test PRIVATE
  ${STWP_MAIN_EXPERIMENT_DIR}/experiment.cpp ${STWP_MAIN_EXPERIMENT_DIR}/report.cpp
  ${STWP_MAIN_EXPERIMENT_DIR}/planners.cpp)
target_include_directories(experiments_experiment_runs_test PRIVATE ${STWP_MAIN_EXPERIMENT_DIR})
# stwp-scenario-check on its two example files.
if(TARGET stwp-scenario-check)
  set(examples ${CMAKE_SOURCE_DIR}/experiments/scenario_check/examples)
  # Both arena formats load (with the newer format's warnings) ...
  add_test(NAME experiments_scenario_check_smoke
    COMMAND stwp-scenario-check ${examples}/classic.json ${examples}/tasks.json)
  set_tests_properties(experiments_scenario_check_smoke PROPERTIES
    PASS_REGULAR_EXPRESSION "ok .*classic.json: arena-rosnav classic, 2 scene\\(s\\), 0 warning.*ok .*tasks.json: arena-rosnav tasks, 1 scene\\(s\\).*2 loaded, 0 failed")
  # ... and in strict mode the newer file's approximations are errors (exit 1).
  add_test(NAME experiments_scenario_check_strict
    COMMAND stwp-scenario-check --strict ${examples}/tasks.json)
  set_tests_properties(experiments_scenario_check_strict PROPERTIES
    PASS_REGULAR_EXPRESSION "FAILED .*tasks.json: field .*strict mode.*0 loaded, 1 failed")
endif()
# The ROS-free half of stwp_ros_waypoints (experiments/ros_waypoints), built without ROS.
set(STWP_ROS_WAYPOINTS_DIR ${CMAKE_SOURCE_DIR}/experiments/ros_waypoints)
stwp_add_test(experiments_ros_node_core_test ros_node_core_test.cpp stwp::stwp)
target_sources(experiments_ros_node_core_test PRIVATE
  ${STWP_ROS_WAYPOINTS_DIR}/node_core.cpp ${STWP_MAIN_EXPERIMENT_DIR}/planners.cpp)
target_include_directories(experiments_ros_node_core_test PRIVATE
  ${STWP_ROS_WAYPOINTS_DIR} ${STWP_MAIN_EXPERIMENT_DIR})
