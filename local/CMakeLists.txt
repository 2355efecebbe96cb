file(GLOB STWP_LOCAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
stwp_add_library(local
  SOURCES ${STWP_LOCAL_SOURCES}
  DEPS stwp::core stwp::sim)
# Where DefaultCadrlModelPath() looks for the CADRL weights after $STWP_DATA_DIR and the
# running program's prefix: the configured install prefix's share/stwp (the top
# CMakeLists.txt installs local/models there), then the source tree (docs/local.md).
target_compile_definitions(stwp_local PRIVATE
  STWP_INSTALL_DATA_DIR="${CMAKE_INSTALL_FULL_DATADIR}/stwp"
  STWP_SOURCE_DATA_DIR="${STWP_SOURCE_DATA_DIR}")

file(GLOB STWP_LOCAL_BENCH CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
if(STWP_LOCAL_BENCH)
  stwp_add_benchmark(stwp-bench-local SOURCES ${STWP_LOCAL_BENCH} DEPS stwp::local)
endif()
