# stwp-plan: the global planner on one map (map_server YAML or MovingAI .map), one query or a
# MovingAI .scen file; per-query success, length, clearance and times. Its smoke test is
# registered in tests/experiments/.
stwp_add_executable(stwp-plan SOURCES main.cpp DEPS stwp::global stwp::sim CLI11::CLI11 nlohmann_json::nlohmann_json)
