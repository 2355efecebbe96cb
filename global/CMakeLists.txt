# stwp::global — hybrid A*, global B-spline smoothing, landmarks (docs/global.md). The
# generators built on the global plan (SUB-WP, SH-WP) are in waypoints/.
file(GLOB STWP_GLOBAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
stwp_add_library(global
  SOURCES ${STWP_GLOBAL_SOURCES}
  DEPS stwp::core stwp::bspline_ceres Ceres::ceres)

file(GLOB STWP_GLOBAL_BENCH CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
if(STWP_GLOBAL_BENCH)
  stwp_add_benchmark(stwp-bench-global SOURCES ${STWP_GLOBAL_BENCH} DEPS stwp::global stwp::sim)
endif()
