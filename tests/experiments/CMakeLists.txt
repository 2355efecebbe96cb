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
