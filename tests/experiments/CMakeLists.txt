# Tests of the experiment code (experiments/main), compiled from its sources without main.cpp.
set(STWP_MAIN_EXPERIMENT_DIR ${CMAKE_SOURCE_DIR}/experiments/main)
# stwp_add_experiment_test(<name> <source>): a test linked with the experiment's sources.
function(stwp_add_experiment_test name source)
  stwp_add_test(${name} ${source} stwp::stwp nlohmann_json::nlohmann_json Threads::Threads)
  target_sources(${name} PRIVATE
    ${STWP_MAIN_EXPERIMENT_DIR}/experiment.cpp ${STWP_MAIN_EXPERIMENT_DIR}/report.cpp
    ${STWP_MAIN_EXPERIMENT_DIR}/records.cpp ${STWP_MAIN_EXPERIMENT_DIR}/planners.cpp)
  target_include_directories(${name} PRIVATE ${STWP_MAIN_EXPERIMENT_DIR}
    ${STWP_GENERATED_INCLUDE_DIR})
endfunction()
stwp_add_experiment_test(experiments_main_experiment_test main_experiment_test.cpp)
# The whole stack on the office map with 0 obstacles (no experiment sources needed).
stwp_add_test(experiments_zero_obstacle_test zero_obstacle_test.cpp stwp::stwp)
stwp_add_experiment_test(experiments_experiment_runs_test experiment_runs_test.cpp)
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
# stwp-scenes end to end: a tiny family written, read back, and written again identically.
if(TARGET stwp-scenes)
  stwp_add_test(experiments_scenes_binary_test scenes_binary_test.cpp stwp::core)
  add_dependencies(experiments_scenes_binary_test stwp-scenes)
endif()
# Shards, resume after a stop or a SIGKILL, merge and manifests (experiments/main/records.cpp).
stwp_add_experiment_test(experiments_scale_out_test scale_out_test.cpp)
# The local shard driver: 2 shards of a tiny sweep, run as processes and merged.
if(TARGET stwp-experiment)
  add_test(NAME experiments_local_shards_smoke
    COMMAND bash ${CMAKE_SOURCE_DIR}/experiments/cluster/run_local_shards.sh 2
      ${CMAKE_CURRENT_BINARY_DIR}/local_shards_smoke
      --obstacles 2 --speeds 0.5 --episodes 2 --generators goal-only,sh-wp --local straight
      --time-limit 20 --traces 0)
  set_tests_properties(experiments_local_shards_smoke PROPERTIES
    ENVIRONMENT "STWP_EXPERIMENT=$<TARGET_FILE:stwp-experiment>"
    PASS_REGULAR_EXPRESSION "merged 4 of 4 episodes from 2 directories")
endif()
# The ROS-free half of stwp_ros_waypoints (experiments/ros_waypoints), built without ROS.
set(STWP_ROS_WAYPOINTS_DIR ${CMAKE_SOURCE_DIR}/experiments/ros_waypoints)
stwp_add_test(experiments_ros_node_core_test ros_node_core_test.cpp stwp::stwp)
target_sources(experiments_ros_node_core_test PRIVATE
  ${STWP_ROS_WAYPOINTS_DIR}/node_core.cpp ${STWP_MAIN_EXPERIMENT_DIR}/planners.cpp)
target_include_directories(experiments_ros_node_core_test PRIVATE
  ${STWP_ROS_WAYPOINTS_DIR} ${STWP_MAIN_EXPERIMENT_DIR})
# stwp-plan on a small room map and its .scen (a CMake script runs the binary and reads its JSON).
if(TARGET stwp-plan)
  set(STWP_PLAN_DIR ${CMAKE_SOURCE_DIR}/experiments/plan)
  add_test(NAME experiments_plan_smoke
           COMMAND ${CMAKE_COMMAND} -DPLAN=$<TARGET_FILE:stwp-plan> -DDATA=${STWP_PLAN_DIR}/testdata
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/plan_smoke -P ${STWP_PLAN_DIR}/smoke.cmake)
endif()
# Injected faults (core/faults.hpp): one test per fault, whole episodes with every arm.
stwp_add_experiment_test(experiments_fault_injection_test fault_injection_test.cpp)
