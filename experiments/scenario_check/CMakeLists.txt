# stwp-scenario-check: loads scenario files and prints their scenes and warnings.
stwp_add_executable(stwp-scenario-check SOURCES main.cpp DEPS stwp::sim)
# Smoke tests: tests/experiments/CMakeLists.txt (ctest is enabled after this folder).
