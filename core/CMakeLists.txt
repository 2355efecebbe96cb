file(GLOB STWP_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
stwp_add_library(core
  SOURCES ${STWP_CORE_SOURCES}
  DEPS Eigen3::Eigen
  PRIVATE_DEPS yaml-cpp PNG::PNG)

file(GLOB STWP_CORE_BENCH CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
if(STWP_CORE_BENCH)
  stwp_add_benchmark(stwp-bench-core SOURCES ${STWP_CORE_BENCH} DEPS stwp::core stwp::sim)
endif()

add_subdirectory(ceres)
