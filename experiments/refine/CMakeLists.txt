# stwp-refine: refines B-spline problems from JSON files (one or a directory) with the Ceres
# or the Ipopt back-end, and generates map1 problems comparable with EGO-Planner's.
stwp_add_executable(stwp-refine
  SOURCES main.cpp generate.cpp picture.cpp
  DEPS stwp::backend CLI11::CLI11 nlohmann_json::nlohmann_json)
