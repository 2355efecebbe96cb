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
# stwp-scenes end to end: a tiny family written, read back, and written again identically.
if(TARGET stwp-scenes)
  stwp_add_test(experiments_scenes_binary_test scenes_binary_test.cpp stwp::core)
  add_dependencies(experiments_scenes_binary_test stwp-scenes)
endif()
