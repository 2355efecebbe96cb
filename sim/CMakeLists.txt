# stwp::sim — the world the planners are tested in: scenarios (arena-rosnav and our own
# format), the 2-D simulator and its episode protocol, traces and SVG pictures, the built-in
# office map and the seeded scene family (docs/simulator.md, docs/scenario-format.md,
# docs/scenes.md). It needs only core: the planners it drives come in through the interfaces
# of stwp/core/navigation.hpp.
file(GLOB STWP_SIM_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
stwp_add_library(sim
  SOURCES ${STWP_SIM_SOURCES}
  DEPS stwp::core
  PRIVATE_DEPS yaml-cpp nlohmann_json::nlohmann_json)

stwp_add_benchmark(stwp-bench-sim SOURCES bench/simulator_bench.cpp bench/main.cpp DEPS stwp::sim)
