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
# stwp-plan on a small room map and its .scen (a CMake script runs the binary and reads its JSON).
if(TARGET stwp-plan)
  set(STWP_PLAN_DIR ${CMAKE_SOURCE_DIR}/experiments/plan)
  add_test(NAME experiments_plan_smoke
           COMMAND ${CMAKE_COMMAND} -DPLAN=$<TARGET_FILE:stwp-plan> -DDATA=${STWP_PLAN_DIR}/testdata
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/plan_smoke -P ${STWP_PLAN_DIR}/smoke.cmake)
endif()
