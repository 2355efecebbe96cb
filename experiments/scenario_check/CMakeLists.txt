# stwp-scenario-check: loads scenario files and prints their scenes and warnings.
stwp_add_executable(stwp-scenario-check SOURCES main.cpp DEPS stwp::core)
if(STWP_BUILD_TESTS)
  set(examples ${CMAKE_CURRENT_SOURCE_DIR}/examples)
  # Both arena formats load (with the newer format's warnings) ...
  add_test(NAME experiments_scenario_check_smoke
    COMMAND stwp-scenario-check ${examples}/classic.json ${examples}/tasks.json)
  set_tests_properties(experiments_scenario_check_smoke PROPERTIES
    PASS_REGULAR_EXPRESSION "ok .*classic.json: arena-rosnav classic, 2 scene\\(s\\), 0 warning.*ok .*tasks.json: arena-rosnav tasks, 1 scene\\(s\\).*2 loaded, 0 failed")
  # ... and in strict mode the newer file's approximations are errors (exit 1).
  add_test(NAME experiments_scenario_check_strict
    COMMAND stwp-scenario-check --strict ${examples}/tasks.json)
  set_tests_properties(experiments_scenario_check_strict PROPERTIES
    PASS_REGULAR_EXPRESSION "FAILED .*tasks.json: field .*strict mode.*0 loaded, 1 failed")
endif()
