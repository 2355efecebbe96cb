file(GLOB STWP_LOCAL_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
stwp_add_library(local
  SOURCES ${STWP_LOCAL_SOURCES}
  DEPS stwp::core stwp::sim)
# Where the committed CADRL weights live in the source tree (the default model).
target_compile_definitions(stwp_local PRIVATE
  STWP_LOCAL_MODELS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/models")

file(GLOB STWP_LOCAL_BENCH CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
if(STWP_LOCAL_BENCH)
  stwp_add_benchmark(stwp-bench-local SOURCES ${STWP_LOCAL_BENCH} DEPS stwp::local)
endif()
