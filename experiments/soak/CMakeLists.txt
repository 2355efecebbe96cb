# stwp-soak: seeded random episodes (generated scenes, every arm, CADRL and ORCA) for the
# sanitizer builds; peak memory sampled along the run. docs/reliability.md#soak.
stwp_add_executable(stwp-soak
  SOURCES main.cpp soak.cpp ${CMAKE_SOURCE_DIR}/experiments/main/planners.cpp
  DEPS stwp::stwp CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads)
target_include_directories(stwp-soak PRIVATE ${CMAKE_SOURCE_DIR}/experiments/main)
