# stwp-run: one episode of one arm, looked at closely (metrics, per-step CSV, picture, animation);
# linked with the main experiment's library so that its episodes are the experiment's. Its smoke
# tests are registered in tests/experiments/.
include(${CMAKE_SOURCE_DIR}/experiments/main/library.cmake)
stwp_add_executable(stwp-run SOURCES main.cpp run.cpp DEPS stwp_experiment)
target_include_directories(stwp-run PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${STWP_GENERATED_INCLUDE_DIR})
