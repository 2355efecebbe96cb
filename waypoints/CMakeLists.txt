# stwp::waypoints — the three waypoint generators and what they share: SUB-WP and SH-WP on
# the global plan, ST-WP (global plan -> landmarks -> front-end -> back-end -> subgoal), the
# subgoal selector on a trajectory and the layer of parked obstacles (docs/waypoints.md).
file(GLOB STWP_WAYPOINTS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
stwp_add_library(waypoints
  SOURCES ${STWP_WAYPOINTS_SOURCES}
  DEPS stwp::global stwp::frontend stwp::backend)

stwp_add_benchmark(stwp-bench-waypoints SOURCES bench/waypoints_bench.cpp DEPS stwp::waypoints stwp::sim)
