# Front-end of the mid planner: timed Delaunay triangle graph (CGAL) + state-time A*.
# CGAL is included only by src/timed_delaunay_graph.cpp.
stwp_add_library(frontend
  SOURCES
    src/timed_delaunay_graph.cpp
    src/state_time_astar.cpp
    src/frontend.cpp
  DEPS stwp::core
  PRIVATE_DEPS CGAL::CGAL)

stwp_add_benchmark(stwp-bench-frontend SOURCES bench/frontend_bench.cpp DEPS stwp::frontend stwp::sim)
