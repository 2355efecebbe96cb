# Mid-planner back-end (SPEC §4): cost terms, Ceres and Ipopt refiners, subgoal selection,
# the ST-WP waypoint generator.
file(GLOB STWP_BACKEND_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)

# The ST-WP generator needs the global planner and the front-end; everything else needs
# only core. Until those modules exist the generator is left out of the build.
set(STWP_BACKEND_DEPS stwp::core Ceres::ceres PkgConfig::IPOPT)
set(STWP_BACKEND_HAS_STWP OFF)
if(TARGET stwp_global AND TARGET stwp_frontend AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/src/st_wp.cpp)
  list(APPEND STWP_BACKEND_DEPS stwp::global stwp::frontend)
  set(STWP_BACKEND_HAS_STWP ON)
else()
  list(REMOVE_ITEM STWP_BACKEND_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/src/st_wp.cpp)
endif()

stwp_add_library(backend
  SOURCES ${STWP_BACKEND_SOURCES}
  DEPS ${STWP_BACKEND_DEPS}
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
if(STWP_BACKEND_HAS_STWP)
  target_compile_definitions(stwp_backend PUBLIC STWP_BACKEND_HAS_STWP=1)
endif()

file(GLOB STWP_BACKEND_BENCH CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.cpp)
if(STWP_BACKEND_BENCH)
  stwp_add_benchmark(stwp-bench-backend SOURCES ${STWP_BACKEND_BENCH} DEPS stwp::backend)
endif()
