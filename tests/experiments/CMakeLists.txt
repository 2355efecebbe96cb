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
  stwp_add_test(experiments_scenes_binary_test scenes_binary_test.cpp stwp::sim)
  add_dependencies(experiments_scenes_binary_test stwp-scenes)
endif()
# Shards, resume after a stop or a SIGKILL, merge and manifests (experiments/main/records.cpp).
stwp_add_experiment_test(experiments_scale_out_test scale_out_test.cpp)
# The local shard driver: 2 shards of a tiny sweep, run as processes and merged.
if(TARGET stwp-experiment)
  # A fresh output directory: run_local_shards.sh resumes from what it finds there.
  add_test(NAME experiments_local_shards_smoke
    COMMAND bash -c "rm -rf \"$1\" && exec bash \"$0\" 2 \"$1\" \"\${@:2}\""
      ${CMAKE_SOURCE_DIR}/experiments/cluster/run_local_shards.sh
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
# experiments/figures/pool_seeds.py (python3's standard library) on tiny runs of two seeds.
if(TARGET stwp-experiment)
  add_test(NAME experiments_pool_seeds
    COMMAND bash ${CMAKE_SOURCE_DIR}/experiments/figures/pool_seeds_test.sh)
  set_tests_properties(experiments_pool_seeds PROPERTIES
    ENVIRONMENT "STWP_EXPERIMENT=$<TARGET_FILE:stwp-experiment>")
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
                   -DMAP=${CMAKE_SOURCE_DIR}/sim/data/office/office.yaml
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/refine_smoke
                   -P ${CMAKE_SOURCE_DIR}/experiments/refine/smoke.cmake)
endif()
# Injected faults (core/faults.hpp): one test per fault, whole episodes with every arm.
stwp_add_experiment_test(experiments_fault_injection_test fault_injection_test.cpp)
# Exit codes of the experiment binaries (docs/reliability.md#exit-codes): a bad flag or value
# and a malformed input file exit 2, a good tiny run 0 (expect_exit.sh checks the exact code).
set(STWP_EXIT_DIR ${CMAKE_CURRENT_SOURCE_DIR}/exit_codes)
set(STWP_EXIT_OUT ${CMAKE_CURRENT_BINARY_DIR}/exit_codes)
file(MAKE_DIRECTORY ${STWP_EXIT_OUT})
# stwp_add_exit_test(<name> <code> <target> ARGS... [FRESH DIR...]): FRESH directories are
# removed before the run (outputs a run would resume from).
function(stwp_add_exit_test name code target)
  cmake_parse_arguments(ARG "" "" "FRESH" ${ARGN})
  set(fresh)
  foreach(dir ${ARG_FRESH})
    list(APPEND fresh --fresh ${dir})
  endforeach()
  if(TARGET ${target})
    add_test(NAME experiments_exit_${name}
             COMMAND bash ${STWP_EXIT_DIR}/expect_exit.sh ${fresh} ${code} $<TARGET_FILE:${target}>
                     ${ARG_UNPARSED_ARGUMENTS})
    set_tests_properties(experiments_exit_${name} PROPERTIES LABELS exit_codes)
  endif()
endfunction()
set(tiny_run --obstacles 1 --speeds 0.5 --episodes 1 --generators goal-only --local straight
             --time-limit 5 --traces 0)
stwp_add_exit_test(experiment_bad_flag 2 stwp-experiment --no-such-flag)
stwp_add_exit_test(experiment_bad_value 2 stwp-experiment --episodes many)
stwp_add_exit_test(experiment_unknown_generator 2 stwp-experiment ${tiny_run} --generators bogus
                   --out ${STWP_EXIT_OUT}/experiment_unknown)
stwp_add_exit_test(experiment_malformed_scenario 2 stwp-experiment --map builtin:office
                   --scenario ${STWP_EXIT_DIR}/malformed_scenario.json --episodes 1 --traces 0
                   --out ${STWP_EXIT_OUT}/experiment_malformed)
stwp_add_exit_test(experiment_good 0 stwp-experiment ${tiny_run} --out ${STWP_EXIT_OUT}/experiment_good
                   FRESH ${STWP_EXIT_OUT}/experiment_good)
stwp_add_exit_test(experiment_merge_bad_flag 2 stwp-experiment merge --no-such-flag)
stwp_add_exit_test(experiment_merge_missing_dir 2 stwp-experiment merge ${STWP_EXIT_OUT}/no_such_run
                   --out ${STWP_EXIT_OUT}/merge_missing)
stwp_add_exit_test(experiment_merge_good 0 stwp-experiment merge ${STWP_EXIT_OUT}/experiment_good
                   --out ${STWP_EXIT_OUT}/merge_good FRESH ${STWP_EXIT_OUT}/merge_good)
if(TEST experiments_exit_experiment_good)
  set_tests_properties(experiments_exit_experiment_good PROPERTIES FIXTURES_SETUP exit_experiment_run)
  set_tests_properties(experiments_exit_experiment_merge_good PROPERTIES FIXTURES_REQUIRED exit_experiment_run)
endif()
stwp_add_exit_test(plan_bad_flag 2 stwp-plan --no-such-flag)
stwp_add_exit_test(plan_malformed_map 2 stwp-plan --map ${STWP_EXIT_DIR}/malformed_map.yaml
                   --start 1,1 --goal 2,2)
stwp_add_exit_test(plan_good 0 stwp-plan --map ${CMAKE_SOURCE_DIR}/experiments/plan/testdata/rooms.map
                   --start 2.5,2.5 --goal 27.5,12.5)
stwp_add_exit_test(refine_bad_flag 2 stwp-refine --no-such-flag)
stwp_add_exit_test(refine_no_problem 2 stwp-refine)
stwp_add_exit_test(refine_malformed_problem 2 stwp-refine --problem ${STWP_EXIT_DIR}/malformed_problem.json)
stwp_add_exit_test(refine_good 0 stwp-refine --generate ${STWP_EXIT_OUT}/refine_problems --count 1
                   --map ${CMAKE_SOURCE_DIR}/sim/data/office/office.yaml)
stwp_add_exit_test(scenes_bad_flag 2 stwp-scenes --no-such-flag --out ${STWP_EXIT_OUT}/scenes_bad)
stwp_add_exit_test(scenes_bad_kind 2 stwp-scenes --kinds bogus --out ${STWP_EXIT_OUT}/scenes_bad)
stwp_add_exit_test(scenes_good 0 stwp-scenes --count 1 --no-svg --out ${STWP_EXIT_OUT}/scenes_good)
stwp_add_exit_test(scenario_check_bad_flag 2 stwp-scenario-check --no-such-flag x.json)
stwp_add_exit_test(scenario_check_malformed 2 stwp-scenario-check ${STWP_EXIT_DIR}/malformed_scenario.json)
stwp_add_exit_test(scenario_check_good 0 stwp-scenario-check
                   ${CMAKE_SOURCE_DIR}/experiments/scenario_check/examples/classic.json)
stwp_add_exit_test(train_cadrl_bad_flag 2 stwp-train-cadrl --no-such-flag)
stwp_add_exit_test(train_cadrl_malformed_config 2 stwp-train-cadrl
                   --config ${STWP_EXIT_DIR}/malformed_config.json --out ${STWP_EXIT_OUT}/cadrl_bad)
stwp_add_exit_test(eval_local_bad_flag 2 stwp-eval-local --no-such-flag)
stwp_add_exit_test(eval_local_malformed_weights 2 stwp-eval-local --local cadrl
                   --weights ${STWP_EXIT_DIR}/malformed_config.json --episodes 1)
stwp_add_exit_test(eval_local_good 0 stwp-eval-local --local orca --episodes 1 --agents 2)
stwp_add_exit_test(demo_esdf_bad_flag 2 stwp-demo-esdf --no-such-flag)
stwp_add_exit_test(demo_esdf_malformed_map 2 stwp-demo-esdf --map ${STWP_EXIT_DIR}/malformed_map.yaml
                   --out ${STWP_EXIT_OUT}/esdf_bad.png)
stwp_add_exit_test(demo_esdf_good 0 stwp-demo-esdf --out ${STWP_EXIT_OUT}/esdf_good.png)
stwp_add_exit_test(soak_bad_flag 2 stwp-soak --no-such-flag)
stwp_add_exit_test(soak_unknown_arm 2 stwp-soak --arms bogus --episodes 1)
stwp_add_exit_test(soak_good 0 stwp-soak --episodes 2 --time-limit 3 --quiet)
# The soak (docs/reliability.md#soak): 100 seeded episodes on generated scenes with every arm,
# CADRL and ORCA; the script checks the JSON (every episode has an outcome, no exception, no
# planner error) besides the exit status. The full run is `stwp-soak --episodes 2000`; this one
# gives every episode 10 simulated seconds (the default is 20) to keep the sanitizer pass short.
if(TARGET stwp-soak)
  add_test(NAME experiments_soak
           COMMAND ${CMAKE_COMMAND} -DSOAK=$<TARGET_FILE:stwp-soak> -DEPISODES=100
                   "-DEXTRA=--time-limit 10"
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/soak.json
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/soak_check.cmake)
  set_tests_properties(experiments_soak PROPERTIES LABELS soak TIMEOUT 1800)
endif()
stwp_label_tests()
