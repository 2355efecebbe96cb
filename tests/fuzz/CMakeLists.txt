# libFuzzer harnesses of the input readers (STWP_BUILD_FUZZERS=ON, clang only). Each harness
# is one ctest (label `fuzz`) that fuzzes for STWP_FUZZ_SECONDS over a temporary copy of its
# committed seed corpus corpus/<name>/; the source tree is never written.
set(STWP_FUZZ_SECONDS 60 CACHE STRING "Seconds each fuzz ctest runs (-max_total_time)")
set(STWP_FUZZ_TIMEOUT 10 CACHE STRING "Seconds one input may take before it counts as a hang")
set(STWP_FUZZ_RSS_LIMIT_MB 2048 CACHE STRING "Memory limit of a fuzz run (-rss_limit_mb)")

add_custom_target(stwp_fuzzers)
# libFuzzer's coverage instrumentation on what is fuzzed: the readers (the map readers in
# stwp_core, the scenario reader in stwp_sim), the harnesses and what they compile in. The rest
# of the tree has ASan + UBSan only.
set(STWP_FUZZ_INSTRUMENT -fsanitize=fuzzer-no-link)
target_compile_options(stwp_core PRIVATE ${STWP_FUZZ_INSTRUMENT})
target_compile_options(stwp_sim PRIVATE ${STWP_FUZZ_INSTRUMENT})
add_library(stwp_fuzz_util STATIC fuzz_util.cpp)
target_compile_options(stwp_fuzz_util PRIVATE ${STWP_WARNINGS} ${STWP_FUZZ_INSTRUMENT})

# stwp_add_fuzzer(<name> SOURCES ... DEPS ...): binary build/bin/fuzz_<name> and ctest fuzz_<name>.
function(stwp_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;INCLUDES" ${ARGN})
  set(target fuzz_${name})
  add_executable(${target} ${ARG_SOURCES})
  target_compile_options(${target} PRIVATE ${STWP_WARNINGS} ${STWP_FUZZ_INSTRUMENT})
  target_include_directories(${target} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${ARG_INCLUDES})
  target_link_libraries(${target} PRIVATE ${ARG_DEPS} stwp_fuzz_util)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  add_dependencies(stwp_fuzzers ${target})
  add_test(NAME ${target}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/run_harness.sh $<TARGET_FILE:${target}>
                   ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name} ${STWP_FUZZ_SECONDS}
                   ${STWP_FUZZ_TIMEOUT} ${STWP_FUZZ_RSS_LIMIT_MB}
                   ${CMAKE_CURRENT_BINARY_DIR}/artifacts/${name})
  math(EXPR budget "${STWP_FUZZ_SECONDS} + 300")  # corpus loading and the final merge
  set_tests_properties(${target} PROPERTIES LABELS fuzz TIMEOUT ${budget}
                       ENVIRONMENT "TMPDIR=${CMAKE_CURRENT_BINARY_DIR}/tmp")
endfunction()

file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/tmp)

stwp_add_fuzzer(ros_map SOURCES fuzz_ros_map.cpp DEPS stwp::core)
stwp_add_fuzzer(movingai SOURCES fuzz_movingai.cpp DEPS stwp::core)
stwp_add_fuzzer(scenario SOURCES fuzz_scenario.cpp DEPS stwp::sim)
# The problem reader and RefineProblem::IsValid are the two backend files the harness needs;
# they use only core, so they are compiled in directly instead of building the whole backend
# (and with it Ceres, Ipopt and the CGAL front-end).
stwp_add_fuzzer(refine_problem
  SOURCES fuzz_refine_problem.cpp ${PROJECT_SOURCE_DIR}/backend/src/problem_io.cpp
          ${PROJECT_SOURCE_DIR}/backend/src/refine_problem.cpp
  INCLUDES ${PROJECT_SOURCE_DIR}/backend/include
  DEPS stwp::core nlohmann_json::nlohmann_json)
stwp_label_tests()
