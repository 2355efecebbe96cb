# stwp-run: one episode of one arm, looked at closely (metrics, per-step CSV, picture, animation);
# built from the main experiment's sources so that its episodes are the experiment's. Its smoke
# tests are registered in tests/experiments/.
set(STWP_MAIN_EXPERIMENT_DIR ${CMAKE_SOURCE_DIR}/experiments/main)
stwp_add_executable(stwp-run
  SOURCES main.cpp run.cpp
    ${STWP_MAIN_EXPERIMENT_DIR}/experiment.cpp ${STWP_MAIN_EXPERIMENT_DIR}/report.cpp
    ${STWP_MAIN_EXPERIMENT_DIR}/records.cpp ${STWP_MAIN_EXPERIMENT_DIR}/planners.cpp
    ${STWP_MAIN_EXPERIMENT_DIR}/flags.cpp
  DEPS stwp::stwp CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads)
target_include_directories(stwp-run PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${STWP_MAIN_EXPERIMENT_DIR}
  ${STWP_GENERATED_INCLUDE_DIR})
