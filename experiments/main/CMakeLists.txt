include(${CMAKE_CURRENT_SOURCE_DIR}/library.cmake)
stwp_add_executable(stwp-experiment SOURCES main.cpp DEPS stwp_experiment)
target_compile_definitions(stwp-experiment PRIVATE STWP_SOURCE_DATA_DIR="${STWP_SOURCE_DATA_DIR}")
target_include_directories(stwp-experiment PRIVATE ${STWP_GENERATED_INCLUDE_DIR})
