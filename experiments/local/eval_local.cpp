// stwp-eval-local: the CrowdNav-style circle-crossing test of a local planner, or the
// corridor-crossing test (--scene corridor).
//
//   stwp-eval-local --local cadrl|orca|straight --episodes N --seed S [--weights FILE]
//                   [--scene circle|corridor] [--out FILE.json]
//
// Five agents start on a 4 m circle and walk to the antipodal points (ORCA among themselves,
// blind to the robot); the robot drives from (0, -4) to (0, 4). Episode e of seed S is the
// same scene for every planner. Writes success, collision and timeout rates and the mean
// time to goal as JSON. Corridor scenes: a 1.6-3 m corridor of 10-16 m with side recesses,
// 1-4 obstacles crossing it wall to wall (half of them waiting until the robot is within
// 3 m), sometimes one walking along it (CorridorCrossingOptions).
#include <CLI/CLI.hpp>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "../common/exit_codes.hpp"
#include "corridor_json.hpp"
#include "stwp/core/types.hpp"
#include "stwp/local/cadrl.hpp"
#include "stwp/local/crossing.hpp"
#include "stwp/local/goal_seeking.hpp"
#include "stwp/local/orca.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Circle-crossing test of a local planner (CADRL, ORCA or straight-to-goal)"};
  std::string local = "cadrl";
  int episodes = 500;
  std::uint64_t seed = 1;
  std::string weights = stwp::DefaultCadrlModelPath();
  std::string out;
  stwp::CircleCrossingOptions scene;
  stwp::CorridorCrossingOptions corridor;
  std::string scene_kind = "circle";
  stwp::CrossingWorldOptions world;
  bool orca_full_responsibility = false;
  bool per_episode = false;
  bool holonomic = false;
  double sensing_range = world.robot.sensing_range;
  double decision_period = 0.0;
  double safety_margin = stwp::CadrlOptions().lookahead_safety_margin;
  double lookahead = stwp::CadrlOptions().lookahead_time;
  app.add_option("--local", local, "planner: cadrl | orca | straight")
      ->check(CLI::IsMember({"cadrl", "orca", "straight"}));
  app.add_option("--episodes", episodes, "number of seeded episodes")->check(CLI::PositiveNumber);
  app.add_option("--seed", seed, "seed of the scenes");
  app.add_option("--weights", weights, "CADRL weight file");
  app.add_option("--out", out, "write the JSON summary here (stdout summary always)");
  app.add_option("--scene", scene_kind, "circle (CrowdNav) | corridor")
      ->check(CLI::IsMember({"circle", "corridor"}));
  app.add_option("--agents", scene.num_agents, "agents on the circle");
  app.add_option("--radius", scene.circle_radius, "circle radius [m]");
  app.add_option("--agent-speed", scene.agent_speed, "agents' preferred speed [m/s]");
  app.add_option("--time-limit", scene.time_limit, "episode limit [s]");
  app.add_option("--sensing-range", sensing_range, "robot sensing range [m]");
  app.add_flag("--orca-full-responsibility", orca_full_responsibility,
               "ORCA robot takes all of the avoidance (agents do not react to it)");
  app.add_option("--decision-period", decision_period,
                 "CADRL: reuse a decision for this long [s] (0 = every control step)");
  app.add_option("--safety-margin", safety_margin,
                 "CADRL: extra gap the look-ahead counts as a collision [m]");
  app.add_option("--lookahead", lookahead, "CADRL: look-ahead horizon [s]");
  app.add_flag("--holonomic", holonomic, "holonomic robot instead of differential drive");
  app.add_flag("--per-episode", per_episode, "include every episode's outcome in the JSON");
  if (const auto code = stwp::experiments::ParseCommandLine(app, argc, argv)) return *code;

  try {
    scene.robot_start = stwp::Vec2(0.0, -scene.circle_radius);
    scene.robot_goal = stwp::Vec2(0.0, scene.circle_radius);
    world.robot.sensing_range = sensing_range;
    world.robot.holonomic = holonomic;
    std::unique_ptr<stwp::LocalPlanner> planner;
    nlohmann::json planner_json;
    if (local == "cadrl") {
      stwp::CadrlOptions options;
      options.decision_period = decision_period;
      options.lookahead_safety_margin = safety_margin;
      options.lookahead_time = lookahead;
      planner = std::make_unique<stwp::CadrlPlanner>(weights, options);
      planner_json = {{"weights", weights},
                      {"lookahead_time", options.lookahead_time},
                      {"decision_period", options.decision_period},
                      {"lookahead_safety_margin", options.lookahead_safety_margin},
                      {"max_neighbors", options.max_neighbors}};
    } else if (local == "orca") {
      stwp::OrcaPlannerOptions options;
      options.obstacles_reactive = !orca_full_responsibility;
      planner = std::make_unique<stwp::OrcaPlanner>(options);
      planner_json = {{"obstacles_reactive", options.obstacles_reactive},
                      {"time_horizon", options.orca.time_horizon},
                      {"radius_margin", options.radius_margin}};
    } else {
      planner = std::make_unique<stwp::GoalSeekingPlanner>();
    }
    const stwp::CrossingEvalSummary s =
        scene_kind == "corridor"
            ? stwp::EvaluateCorridorCrossing(planner.get(), corridor, world, episodes, seed)
            : stwp::EvaluateCircleCrossing(planner.get(), scene, world, episodes, seed);
    nlohmann::json j;
    j["planner"] = local;
    j["planner_options"] = planner_json;
    j["episodes"] = s.episodes;
    j["seed"] = seed;
    j["scene_kind"] = scene_kind;
    if (scene_kind == "corridor") {
      j["corridor"] = stwp::experiments::ToJson(corridor);
    }
    j["scene"] = {{"agents", scene.num_agents},
                  {"circle_radius", scene.circle_radius},
                  {"agent_speed", scene.agent_speed},
                  {"position_noise", scene.position_noise},
                  {"time_limit", scene.time_limit},
                  {"goal_tolerance", scene.goal_tolerance},
                  {"sensing_range", sensing_range},
                  {"holonomic", holonomic},
                  {"collision_distance", world.sim.collision_distance},
                  {"local_period", world.sim.local_period}};
    j["success_rate"] = s.success_rate;
    j["collision_rate"] = s.collision_rate;
    j["timeout_rate"] = s.timeout_rate;
    j["mean_time_to_goal"] = s.mean_time_to_goal;
    j["mean_path_length"] = s.mean_path_length;
    j["mean_min_gap"] = s.mean_min_gap;
    j["wall_time_s"] = s.wall_time_s;
    j["mean_act_ms"] = 1e3 * s.mean_act_time_s;
    if (per_episode) {
      for (const stwp::CrossingEpisodeOutcome& o : s.outcomes) {
        j["outcomes"].push_back({{"episode", o.episode},
                                 {"status", stwp::ToString(o.status)},
                                 {"success", o.success},
                                 {"collision", o.collision},
                                 {"timeout", o.timeout},
                                 {"time", o.time},
                                 {"time_to_goal", o.time_to_goal},
                                 {"path_length", o.path_length},
                                 {"min_gap", o.min_gap}});
      }
    }
    std::cout << local << ": episodes " << s.episodes << "  success " << s.success_rate
              << "  collision " << s.collision_rate << "  timeout " << s.timeout_rate
              << "  mean time to goal " << s.mean_time_to_goal << " s  (" << s.wall_time_s
              << " s wall)\n";
    if (!out.empty()) {
      std::ofstream f(out);
      if (!f) throw stwp::InputError(out, "--out", out, "cannot open for writing");
      f << j.dump(2) << "\n";
    }
  } catch (const std::exception& e) {
    return stwp::experiments::ExitCodeFor("stwp-eval-local", e);
  }
  return stwp::experiments::kExitDone;
}
