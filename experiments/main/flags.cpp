#include "flags.hpp"

namespace stwp::experiments {

std::vector<CLI::Option*> AddEpisodeFlags(CLI::App* app, ExperimentConfig* config) {
  ExperimentConfig& c = *config;
  return {
      app->add_option("--map", c.map, "builtin:office or a map_server YAML (needs --scenario)"),
      app->add_option("--scenario", c.scenario_files,
                      "arena-rosnav or stwp scenario files (instead of generated crowds)"),
      app->add_option("--suite", c.suite,
                      "a directory of scenes from stwp-scenes (<scene>/map.yaml + scenario.json): "
                      "every scene on its own map, one table per scene kind"),
      app->add_flag("--strict", c.strict, "scenario files: unknown keys are errors, not warnings"),
      app->add_option("--local", c.local, "local planner: cadrl | orca | straight"),
      app->add_option("--seed", c.seed, "master seed"),
      app->add_option(
          "--door-keep-out", c.door_keep_out,
          "generated obstacle legs keep this far from the doors on the route [m]; 0 = off"),
      app->add_option("--trigger-range", c.trigger_range,
                      "generated obstacles start when the robot comes this close to where their "
                      "leg crosses the route [m] (default 3); 0 = all move from t = 0"),
      app->add_option("--phase-jitter", c.phase_jitter,
                      "scenario files: per episode, advance each obstacle along its cycle by a "
                      "seeded random time in [-J, J] s (default 2); 0 = run the file as written"),
      app->add_option("--time-limit", c.sim.time_limit, "episode time limit [s] (default 180)"),
      app->add_option("--goal-tolerance", c.sim.goal_tolerance, "goal tolerance [m]"),
      app->add_flag("--occlusion", c.sim.occlusion, "walls hide dynamic obstacles"),
      app->add_option("--stuck-after", c.sim.stuck_after_s,
                      "no-progress detector: seconds without getting 0.25 m closer to the goal "
                      "(along the map) before the generator is told (default 10); 0 = off"),
      app->add_flag("!--no-obstacle-layer", c.planners.obstacle_layer,
                    "parked obstacles do not join the global planners' map (the paper's set-up)"),
      app->add_option("--backend", c.planners.backend, "ST-WP back-end: ceres | ipopt | none"),
      app->add_option("--ceres-solver", c.planners.ceres_solver, "Ceres solver by name"),
      app->add_flag("!--no-frontend", c.planners.use_frontend,
                    "ST-WP ablation: skip the timed-Delaunay front-end"),
      app->add_flag("--final-goal-only", c.planners.landmarks_final_goal_only,
                    "ablation: mid target is the final goal, not the next landmark"),
      app->add_option("--subgoal-lead", c.planners.subgoal_lead,
                      "ST-WP: subgoal at most this far ahead in trajectory time [s] (default 3); "
                      "0 = no limit (the reference rule)"),
      app->add_option("--cadrl-weights", c.planners.cadrl_weights, "CADRL weight file"),
  };
}

}  // namespace stwp::experiments
