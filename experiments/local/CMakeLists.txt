# Training and evaluation of the local planners (docs/local.md).
stwp_add_executable(stwp-train-cadrl SOURCES train_cadrl.cpp
  DEPS stwp::local CLI11::CLI11 nlohmann_json::nlohmann_json)
stwp_add_executable(stwp-eval-local SOURCES eval_local.cpp
  DEPS stwp::local CLI11::CLI11 nlohmann_json::nlohmann_json)
