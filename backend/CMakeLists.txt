# Mid-planner back-end (docs/backend.md): B-spline refinement of a timed path as a Ceres or
# an Ipopt problem (cost terms, collision pairs, the dense trajectory check, problem files).
# It needs only core; ST-WP, which drives it, is in waypoints/.
file(GLOB STWP_BACKEND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
stwp_add_library(backend
  SOURCES ${STWP_BACKEND_SOURCES}
  DEPS stwp::core stwp::bspline_ceres Ceres::ceres PkgConfig::IPOPT
  PRIVATE_DEPS nlohmann_json::nlohmann_json)

stwp_add_benchmark(stwp-bench-backend SOURCES bench/backend_bench.cpp DEPS stwp::backend stwp::sim)
