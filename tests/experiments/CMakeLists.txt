# Tests of the experiment code (experiments/main), linked with its library (without main.cpp).
include(${CMAKE_SOURCE_DIR}/experiments/main/library.cmake)
# stwp_add_experiment_test(<name> <source>): a test linked with the experiment's library.
function(stwp_add_experiment_test name source)
  stwp_add_test(${name} ${source} stwp_experiment)
  target_include_directories(${name} PRIVATE ${STWP_GENERATED_INCLUDE_DIR})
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
stwp_add_test(experiments_ros_node_core_test ros_node_core_test.cpp stwp_experiment)
target_sources(experiments_ros_node_core_test PRIVATE ${STWP_ROS_WAYPOINTS_DIR}/node_core.cpp)
target_include_directories(experiments_ros_node_core_test PRIVATE ${STWP_ROS_WAYPOINTS_DIR})
# stwp-plan on a small room map and its .scen (a CMake script runs the binary and reads its JSON).
if(TARGET stwp-plan)
  set(STWP_PLAN_DIR ${CMAKE_SOURCE_DIR}/experiments/plan)
  add_test(NAME experiments_plan_smoke
           COMMAND ${CMAKE_COMMAND} -DPLAN=$<TARGET_FILE:stwp-plan> -DDATA=${STWP_PLAN_DIR}/testdata
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/plan_smoke -P ${STWP_PLAN_DIR}/smoke.cmake)
endif()
# Wilson / Student-t / Newcombe / McNemar against published values, figure.csv / figure.svg /
# overlays / paired comparisons on a synthetic result (stats.cpp, figures.cpp, report.cpp).
stwp_add_experiment_test(experiments_report_figures_test report_figures_test.cpp)
# Options by name: every manifest option settable by --set, config files, errors.
stwp_add_experiment_test(experiments_options_test options_test.cpp)
if(TARGET stwp-experiment)
  set_tests_properties(experiments_options_test PROPERTIES
    ENVIRONMENT "STWP_EXPERIMENT=$<TARGET_FILE:stwp-experiment>")
endif()
# Optional: experiments/figures/plot.py (matplotlib) on a tiny sweep; skipped without matplotlib.
if(TARGET stwp-experiment)
  add_test(NAME experiments_plot_py
    COMMAND bash ${CMAKE_SOURCE_DIR}/experiments/figures/plot_test.sh)
  set_tests_properties(experiments_plot_py PROPERTIES
    ENVIRONMENT "STWP_EXPERIMENT=$<TARGET_FILE:stwp-experiment>" SKIP_RETURN_CODE 77)
endif()
# stwp-run: its outputs (metrics, CSV, picture, GIF) and the main experiment's episode.
if(TARGET stwp-run)
  set(STWP_RUN_DIR ${CMAKE_SOURCE_DIR}/experiments/run)
  add_test(NAME experiments_run_smoke
           COMMAND ${CMAKE_COMMAND} -DRUN=$<TARGET_FILE:stwp-run>
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/run_smoke -P ${STWP_RUN_DIR}/smoke.cmake)
  if(TARGET stwp-experiment AND TARGET stwp-scenes)
    add_test(NAME experiments_run_same_episode
             COMMAND ${CMAKE_COMMAND} -DRUN=$<TARGET_FILE:stwp-run>
                     -DEXPERIMENT=$<TARGET_FILE:stwp-experiment> -DSCENES=$<TARGET_FILE:stwp-scenes>
                     -DOUT=${CMAKE_CURRENT_BINARY_DIR}/run_same_episode
                     -P ${STWP_RUN_DIR}/same_episode.cmake)
  endif()
endif()
# Good-input smoke runs of the other binaries (a CMake script runs each and parses its files).
if(TARGET stwp-demo-esdf)
  add_test(NAME experiments_demo_esdf_smoke
           COMMAND ${CMAKE_COMMAND} -DDEMO=$<TARGET_FILE:stwp-demo-esdf>
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/demo_esdf_smoke
                   -P ${CMAKE_SOURCE_DIR}/experiments/demo_esdf/smoke.cmake)
endif()
if(TARGET stwp-train-cadrl AND TARGET stwp-eval-local)
  add_test(NAME experiments_local_smoke
           COMMAND ${CMAKE_COMMAND} -DTRAIN=$<TARGET_FILE:stwp-train-cadrl>
                   -DEVAL=$<TARGET_FILE:stwp-eval-local> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/local_smoke
                   -P ${CMAKE_SOURCE_DIR}/experiments/local/smoke.cmake)
endif()
if(TARGET stwp-refine)
  add_test(NAME experiments_refine_smoke
           COMMAND ${CMAKE_COMMAND} -DREFINE=$<TARGET_FILE:stwp-refine>
                   -DMAP=${CMAKE_SOURCE_DIR}/core/data/office/office.yaml
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/refine_smoke
                   -P ${CMAKE_SOURCE_DIR}/experiments/refine/smoke.cmake)
endif()
