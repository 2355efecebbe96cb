stwp_add_executable(stwp-experiment
  SOURCES main.cpp experiment.cpp report.cpp records.cpp planners.cpp flags.cpp
  DEPS stwp::stwp CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads)
target_compile_definitions(stwp-experiment PRIVATE STWP_SOURCE_DATA_DIR="${STWP_SOURCE_DATA_DIR}")
target_include_directories(stwp-experiment PRIVATE ${STWP_GENERATED_INCLUDE_DIR})
