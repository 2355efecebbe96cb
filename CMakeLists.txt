cmake_minimum_required(VERSION 3.18)
project(stwp VERSION 0.1.0 LANGUAGES CXX)

# ---------------------------------------------------------------------------
# Build configuration
# ---------------------------------------------------------------------------
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  # CGAL and Ceres are very slow without optimisation; default to an optimised build.
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)

option(STWP_BUILD_TESTS "Build the test suite" ON)
option(STWP_BUILD_BENCHMARKS "Build the Google Benchmark binaries" ON)
option(STWP_BUILD_EXPERIMENTS "Build the experiment binaries" ON)
option(STWP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(STWP_BUILD_FUZZERS "Build the libFuzzer harnesses of the input readers (needs clang)" OFF)
option(STWP_FUZZ_COVERAGE "Add source-based coverage instrumentation to the fuzz build" OFF)
# The optional ROS 1 bridge stwp_ros_waypoints and its integration test (ctest -L ros); needs
# the Debian ROS packages of experiments/ros_waypoints/install_ros.sh. The library never does.
option(STWP_BUILD_ROS "Build the ROS 1 node stwp_ros_waypoints and its ros-labelled test" OFF)
# tests/run_all.sh turns this on under CI (CI=true), for the GCC and the clang build alike.
option(STWP_WERROR "Treat compiler warnings in stwp's own code as errors" OFF)

set(STWP_WARNINGS -Wall -Wextra -Wpedantic -Wshadow=local -Wnon-virtual-dtor)
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  # clang has no -Wshadow=local; its -Wshadow is the nearest (locals and globals, not fields).
  list(TRANSFORM STWP_WARNINGS REPLACE "^-Wshadow=local$" "-Wshadow")
endif()
if(STWP_WERROR)
  list(APPEND STWP_WARNINGS -Werror)
endif()
if(STWP_SANITIZE AND NOT STWP_BUILD_FUZZERS)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(STWP_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "STWP_BUILD_FUZZERS needs clang (libFuzzer), not ${CMAKE_CXX_COMPILER_ID}: "
                        "configure with -DCMAKE_CXX_COMPILER=clang++ (tests/fuzz/run.sh does)")
  endif()
  # Everything gets ASan + UBSan (so STWP_SANITIZE adds nothing here); libFuzzer's coverage
  # instrumentation only the code the harnesses fuzz (stwp_core, the harnesses and the files
  # they compile in, tests/fuzz/CMakeLists.txt): on the rest of the tree it would cost 15-20 %
  # compile time and slow every sanitized test for no gain. Only the harnesses link libFuzzer's
  # main. The soak and the tests can share this build: tests/run_all.sh runs the soak and the
  # harnesses from one tree.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  if(STWP_FUZZ_COVERAGE)
    add_compile_options(-fprofile-instr-generate -fcoverage-mapping)
    add_link_options(-fprofile-instr-generate)
  endif()
endif()

# ---------------------------------------------------------------------------
# Dependencies (Debian 12 packages; see install.sh)
# ---------------------------------------------------------------------------
find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(glog CONFIG QUIET)
find_package(Ceres REQUIRED)
find_package(CGAL REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PNG REQUIRED)
if(STWP_BUILD_EXPERIMENTS OR STWP_BUILD_TESTS)
  find_package(CLI11 REQUIRED)
endif()
if(STWP_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()
if(STWP_BUILD_ROS)
  if(NOT STWP_BUILD_EXPERIMENTS)
    message(FATAL_ERROR "STWP_BUILD_ROS=ON needs STWP_BUILD_EXPERIMENTS=ON (the node lives in experiments/)")
  endif()
  # roscpp's CMake config works from plain CMake. The message packages' configs pull in
  # catkin (and its Python), so only their generated headers are looked up.
  # roscpp's config adds compile definitions to the whole directory; keep them on the ROS
  # targets only, so that switching the bridge on does not rebuild the library.
  get_directory_property(STWP_DEFS_BEFORE_ROS COMPILE_DEFINITIONS)
  find_package(roscpp REQUIRED)
  get_directory_property(STWP_ROS_DEFS COMPILE_DEFINITIONS)
  set_directory_properties(PROPERTIES COMPILE_DEFINITIONS "${STWP_DEFS_BEFORE_ROS}")
  if(STWP_DEFS_BEFORE_ROS)
    list(REMOVE_ITEM STWP_ROS_DEFS ${STWP_DEFS_BEFORE_ROS})
  endif()
  foreach(header std_msgs/Header.h geometry_msgs/PoseStamped.h nav_msgs/OccupancyGrid.h
                 visualization_msgs/MarkerArray.h diagnostic_msgs/DiagnosticArray.h)
    get_filename_component(msg ${header} DIRECTORY)
    find_path(STWP_ROS_${msg}_INCLUDE NAMES ${header})
    if(NOT STWP_ROS_${msg}_INCLUDE)
      message(FATAL_ERROR "ROS message headers of ${msg} not found; run experiments/ros_waypoints/install_ros.sh")
    endif()
  endforeach()
  add_library(stwp_ros_deps INTERFACE)
  target_include_directories(stwp_ros_deps SYSTEM INTERFACE ${roscpp_INCLUDE_DIRS}
    ${STWP_ROS_std_msgs_INCLUDE} ${STWP_ROS_geometry_msgs_INCLUDE} ${STWP_ROS_nav_msgs_INCLUDE}
    ${STWP_ROS_visualization_msgs_INCLUDE} ${STWP_ROS_diagnostic_msgs_INCLUDE})
  target_link_libraries(stwp_ros_deps INTERFACE ${roscpp_LIBRARIES} Threads::Threads)
  target_compile_definitions(stwp_ros_deps INTERFACE ${STWP_ROS_DEFS})
endif()

include(GNUInstallDirs)

# Directory holding the shared real-world data (maps, scenarios) used by some tests.
# A user's clone usually has none; those tests skip with a message.
set(STWP_SHARED_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH "Shared test data directory")
# Directory holding stwp's own built-in data (office map, trained weights).
set(STWP_SOURCE_DATA_DIR "${CMAKE_SOURCE_DIR}")

# stwp_add_library(<module> SOURCES ... DEPS ...): library stwp_<module>, alias stwp::<module>.
function(stwp_add_library module)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(stwp_${module} ${ARG_SOURCES})
  add_library(stwp::${module} ALIAS stwp_${module})
  set_target_properties(stwp_${module} PROPERTIES EXPORT_NAME ${module} OUTPUT_NAME stwp_${module})
  target_include_directories(stwp_${module} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_options(stwp_${module} PRIVATE ${STWP_WARNINGS})
  target_link_libraries(stwp_${module} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  install(TARGETS stwp_${module} EXPORT stwpTargets
    ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
    LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
    RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
endfunction()

# stwp_add_executable(<name> SOURCES ... DEPS ...): lands in build/bin/<name>.
function(stwp_add_executable name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_compile_options(${name} PRIVATE ${STWP_WARNINGS})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS})
endfunction()

# Test sources compile at STWP_TEST_OPTIMIZATION in the optimised build types; the libraries
# they test keep the build type's level. -O1 instead of -O3 takes 35-45 % less compile time on
# them (GoogleTest, nlohmann-json and Eigen code; measured on the double-integrator and the
# figures tests) and changes no result: without -ffast-math and FMA the optimisation level
# does not change floating-point results on x86-64 (the main experiment's episode records are
# byte-identical with -O1 and -O3 driver code). Only tests: in a binary, the linker keeps one
# copy of each template instance (Eigen's float matrix product of CADRL, for instance), and
# an -O1 copy from a driver source made a whole experiment 30 % slower (measured).
set(STWP_TEST_OPTIMIZATION "-O1" CACHE STRING
    "Optimisation of the test sources in Release/RelWithDebInfo/MinSizeRel builds; empty = the build type's")

# stwp_add_benchmark(<name> SOURCES ... DEPS ...): a Google Benchmark binary in build/bin.
function(stwp_add_benchmark name)
  if(STWP_BUILD_BENCHMARKS)
    cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
    stwp_add_executable(${name} SOURCES ${ARG_SOURCES} DEPS ${ARG_DEPS} benchmark::benchmark)
    target_compile_definitions(${name} PRIVATE
      STWP_SHARED_DATA_DIR="${STWP_SHARED_DATA_DIR}" STWP_SOURCE_DATA_DIR="${STWP_SOURCE_DATA_DIR}")
  endif()
endfunction()

# stwp_add_test(<name> <source> [libs...]): one GoogleTest binary registered with ctest.
# Tests see STWP_SHARED_DATA_DIR (may not exist) and STWP_SOURCE_DATA_DIR.
function(stwp_add_test name source)
  add_executable(${name} ${source})
  target_compile_options(${name} PRIVATE ${STWP_WARNINGS})
  if(STWP_TEST_OPTIMIZATION)
    target_compile_options(${name} PRIVATE
      $<$<CONFIG:Release,RelWithDebInfo,MinSizeRel>:${STWP_TEST_OPTIMIZATION}>)
  endif()
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_SOURCE_DIR}/tests/common)
  target_compile_definitions(${name} PRIVATE
    STWP_SHARED_DATA_DIR="${STWP_SHARED_DATA_DIR}" STWP_SOURCE_DATA_DIR="${STWP_SOURCE_DATA_DIR}"
    STWP_BINARY_DIR="${CMAKE_BINARY_DIR}")
  add_test(NAME ${name} COMMAND ${name} WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
endfunction()

# Tests that take more than ~5 s on the 2-core machine carry the label `slow`, every other one
# `fast` (`ctest -L fast` is the quick loop while editing). Each tests/ folder calls
# stwp_label_tests() last; a test's own labels (soak, fuzz, ros, exit_codes) are kept.
set(STWP_SLOW_TESTS global_any_map_test experiments_scale_out_test backend_refiner_test
    experiments_plot_py experiments_experiment_runs_test sim_scene_family_test
    experiments_run_same_episode experiments_pool_seeds backend_ipopt_threads_test
    install_consumer experiments_soak ros_waypoints_integration)
function(stwp_label_tests)
  get_property(tests DIRECTORY PROPERTY TESTS)
  foreach(test ${tests})
    if(test IN_LIST STWP_SLOW_TESTS OR test MATCHES "^fuzz_")
      set_property(TEST ${test} APPEND PROPERTY LABELS slow)
    else()
      set_property(TEST ${test} APPEND PROPERTY LABELS fast)
    endif()
  endforeach()
endfunction()

# ---------------------------------------------------------------------------
# Modules, in pipeline order. A module links only core and modules upstream of it.
# ---------------------------------------------------------------------------
add_subdirectory(core)
foreach(module sim global frontend backend local waypoints)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()

add_library(stwp_stwp INTERFACE)
add_library(stwp::stwp ALIAS stwp_stwp)
set_target_properties(stwp_stwp PROPERTIES EXPORT_NAME stwp)
foreach(module core sim global frontend backend local waypoints)
  if(TARGET stwp_${module})
    target_link_libraries(stwp_stwp INTERFACE stwp_${module})
  endif()
endforeach()
install(TARGETS stwp_stwp EXPORT stwpTargets)

# What built the experiment binaries (their manifests): version, git commit and dirty flag at
# configure time ("unknown" outside a git checkout), compiler and build type.
set(STWP_GIT_DESCRIBE unknown)
set(STWP_GIT_COMMIT unknown)
set(STWP_GIT_DIRTY 0)
find_package(Git QUIET)
if(GIT_FOUND)
  execute_process(COMMAND ${GIT_EXECUTABLE} describe --always --dirty
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE describe RESULT_VARIABLE describe_rc
    OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  execute_process(COMMAND ${GIT_EXECUTABLE} rev-parse HEAD
    WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE commit RESULT_VARIABLE commit_rc
    OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  if(describe_rc EQUAL 0 AND commit_rc EQUAL 0)
    set(STWP_GIT_DESCRIBE ${describe})
    set(STWP_GIT_COMMIT ${commit})
    if(describe MATCHES "-dirty$")
      set(STWP_GIT_DIRTY 1)
    endif()
  endif()
endif()
set(STWP_GENERATED_INCLUDE_DIR ${CMAKE_BINARY_DIR}/generated)
configure_file(${CMAKE_SOURCE_DIR}/cmake/stwp_build_info.hpp.in
  ${STWP_GENERATED_INCLUDE_DIR}/stwp_build_info.hpp @ONLY)

if(STWP_BUILD_EXPERIMENTS)
  add_subdirectory(experiments)
endif()
if(STWP_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
if(STWP_BUILD_FUZZERS)
  enable_testing()
  add_subdirectory(tests/fuzz)
endif()

# ---------------------------------------------------------------------------
# Installed CMake package: find_package(stwp) + target_link_libraries(... stwp::stwp)
# ---------------------------------------------------------------------------
include(CMakePackageConfigHelpers)
set(STWP_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/stwp)
install(EXPORT stwpTargets NAMESPACE stwp:: DESTINATION ${STWP_CMAKE_DIR})
configure_package_config_file(${CMAKE_CURRENT_SOURCE_DIR}/core/stwpConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/stwpConfig.cmake INSTALL_DESTINATION ${STWP_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/stwpConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/stwpConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/stwpConfigVersion.cmake
  DESTINATION ${STWP_CMAKE_DIR})
install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/sim/data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/stwp/sim/data)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/local/models)
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/local/models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/stwp/local/models)
endif()
