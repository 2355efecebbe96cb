# The main experiment's code (everything but main.cpp) as one static library, stwp_experiment:
# stwp-experiment, stwp-run and the experiment tests link it, so its sources compile once per
# build tree. Included from experiments/main and from tests/experiments (a tree may build the
# tests without the experiment binaries).
if(NOT TARGET stwp_experiment)
  set(STWP_MAIN_EXPERIMENT_DIR ${CMAKE_SOURCE_DIR}/experiments/main)
  add_library(stwp_experiment STATIC
    ${STWP_MAIN_EXPERIMENT_DIR}/experiment.cpp ${STWP_MAIN_EXPERIMENT_DIR}/report.cpp
    ${STWP_MAIN_EXPERIMENT_DIR}/records.cpp ${STWP_MAIN_EXPERIMENT_DIR}/planners.cpp
    ${STWP_MAIN_EXPERIMENT_DIR}/options.cpp ${STWP_MAIN_EXPERIMENT_DIR}/stats.cpp
    ${STWP_MAIN_EXPERIMENT_DIR}/figures.cpp ${STWP_MAIN_EXPERIMENT_DIR}/flags.cpp)
  target_compile_options(stwp_experiment PRIVATE ${STWP_WARNINGS})
  target_include_directories(stwp_experiment PUBLIC ${STWP_MAIN_EXPERIMENT_DIR}
    PRIVATE ${STWP_GENERATED_INCLUDE_DIR})
  target_link_libraries(stwp_experiment PUBLIC stwp::stwp CLI11::CLI11
    nlohmann_json::nlohmann_json yaml-cpp Threads::Threads)
endif()
