// stwp-train-cadrl: trains the CADRL value network from scratch (ORCA imitation, then RL).
//
//   stwp-train-cadrl --seed 1 --episodes-il 3000 --episodes-rl 1500 --out cadrl.bin
//                    [--config options.json] [--max-minutes 60]
//
// Writes <out> (the weights), <out>.config.json (every option, the seed and the command),
// <out>.curve.csv and <out>.curve.svg (the learning curve).
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "../common/exit_codes.hpp"
#include "corridor_json.hpp"
#include "stwp/core/budget.hpp"
#include "stwp/core/types.hpp"
#include "stwp/core/validation.hpp"
#include "stwp/local/cadrl_trainer.hpp"

namespace {

using nlohmann::json;
using stwp::InputError;
using stwp::experiments::CorridorFields;
using stwp::experiments::ToJson;

// --- Options <-> JSON. Reading rejects unknown keys so a typo cannot pass silently.

json ToJson(const stwp::RandomCrossingOptions& o) {
  return {{"min_agents", o.min_agents},
          {"max_agents", o.max_agents},
          {"min_radius", o.min_radius},
          {"max_radius", o.max_radius},
          {"min_agent_speed", o.min_agent_speed},
          {"max_agent_speed", o.max_agent_speed},
          {"min_agent_radius", o.min_agent_radius},
          {"max_agent_radius", o.max_agent_radius},
          {"position_noise", o.position_noise},
          {"max_heading_offset", o.max_heading_offset},
          {"time_limit", o.time_limit},
          {"goal_tolerance", o.goal_tolerance}};
}

json ToJson(const stwp::CadrlOptions& o) {
  return {{"lookahead_time", o.lookahead_time},
          {"propagation_step", o.propagation_step},
          {"speed_fractions", o.speed_fractions},
          {"omega_fractions", o.omega_fractions},
          {"goal_tolerance", o.goal_tolerance},
          {"lookahead_safety_margin", o.lookahead_safety_margin},
          {"max_neighbors", o.max_neighbors},
          {"wall_clearance", o.wall_clearance},
          {"reward",
           {{"gamma", o.reward.gamma},
            {"goal_reward", o.reward.goal_reward},
            {"collision_reward", o.reward.collision_reward},
            {"discomfort_distance", o.reward.discomfort_distance},
            {"discomfort_offset", o.reward.discomfort_offset},
            {"discomfort_slope", o.reward.discomfort_slope},
            {"collision_margin", o.reward.collision_margin}}}};
}

json ToJson(const stwp::CadrlTrainerOptions& o) {
  return {{"seed", o.seed},
          {"hidden", o.hidden},
          {"policy", ToJson(o.policy)},
          {"decision_period", o.decision_period},
          {"episodes_il", o.episodes_il},
          {"il_scenes", ToJson(o.il_scenes)},
          {"teacher",
           {{"obstacles_reactive", o.teacher.obstacles_reactive},
            {"radius_margin", o.teacher.radius_margin},
            {"time_horizon", o.teacher.orca.time_horizon}}},
          {"teacher_weights", o.teacher_weights},
          {"teacher_noise", o.teacher_noise},
          {"il_epochs", o.il_epochs},
          {"il_learning_rate", o.il_learning_rate},
          {"batch_size", o.batch_size},
          {"episodes_rl", o.episodes_rl},
          {"rl_scenes", ToJson(o.rl_scenes)},
          {"epsilon_start", o.epsilon_start},
          {"epsilon_end", o.epsilon_end},
          {"epsilon_decay_episodes", o.epsilon_decay_episodes},
          {"replay_capacity", o.replay_capacity},
          {"batches_per_episode", o.batches_per_episode},
          {"rl_learning_rate", o.rl_learning_rate},
          {"target_update_episodes", o.target_update_episodes},
          {"keep_il_samples", o.keep_il_samples},
          {"free_space_fraction", o.free_space_fraction},
          {"feature_set", o.feature_set},
          {"corridor_fraction", o.corridor_fraction},
          {"corridor_scenes", ToJson(o.corridor_scenes)},
          {"training_sensing_range", o.training_sensing_range},
          {"rl_sensing_range", o.rl_sensing_range},
          {"validation_every", o.validation_every},
          {"validation_episodes", o.validation_episodes}};
}

class Reader {
 public:
  Reader(const json& j, std::string file, std::string prefix)
      : j_(j), file_(std::move(file)), prefix_(std::move(prefix)) {
    if (!j_.is_object())
      throw InputError(file_, prefix_.empty() ? "<root>" : prefix_, "", "expected an object");
  }
  template <typename T>
  void Get(const char* key, T* value) {
    seen_.push_back(key);
    if (!j_.contains(key)) return;
    try {
      *value = j_.at(key).get<T>();
    } catch (const json::exception& e) {
      throw InputError(file_, prefix_ + key, j_.at(key).dump(),
                       std::string("wrong type: ") + e.what());
    }
  }
  Reader Child(const char* key) {
    seen_.push_back(key);
    static const json kEmpty = json::object();
    return Reader(j_.contains(key) ? j_.at(key) : kEmpty, file_, prefix_ + key + ".");
  }
  void Finish() const {
    for (auto it = j_.begin(); it != j_.end(); ++it) {
      if (std::find(seen_.begin(), seen_.end(), it.key()) == seen_.end()) {
        throw InputError(file_, prefix_ + it.key(), "", "unknown option");
      }
    }
  }

 private:
  const json& j_;
  std::string file_, prefix_;
  std::vector<std::string> seen_;
};

void Read(Reader r, stwp::RandomCrossingOptions* o) {
  r.Get("min_agents", &o->min_agents);
  r.Get("max_agents", &o->max_agents);
  r.Get("min_radius", &o->min_radius);
  r.Get("max_radius", &o->max_radius);
  r.Get("min_agent_speed", &o->min_agent_speed);
  r.Get("max_agent_speed", &o->max_agent_speed);
  r.Get("min_agent_radius", &o->min_agent_radius);
  r.Get("max_agent_radius", &o->max_agent_radius);
  r.Get("position_noise", &o->position_noise);
  r.Get("max_heading_offset", &o->max_heading_offset);
  r.Get("time_limit", &o->time_limit);
  r.Get("goal_tolerance", &o->goal_tolerance);
  r.Finish();
}

void Read(Reader r, stwp::CorridorCrossingOptions* o) {
  CorridorFields(*o, [&r](const char* name, auto& value) { r.Get(name, &value); });
  r.Finish();
}

void Read(const json& j, const std::string& file, stwp::CadrlTrainerOptions* o) {
  Reader r(j, file, "");
  r.Get("seed", &o->seed);
  r.Get("hidden", &o->hidden);
  {
    Reader p = r.Child("policy");
    p.Get("lookahead_time", &o->policy.lookahead_time);
    p.Get("propagation_step", &o->policy.propagation_step);
    p.Get("speed_fractions", &o->policy.speed_fractions);
    p.Get("omega_fractions", &o->policy.omega_fractions);
    p.Get("goal_tolerance", &o->policy.goal_tolerance);
    p.Get("lookahead_safety_margin", &o->policy.lookahead_safety_margin);
    p.Get("max_neighbors", &o->policy.max_neighbors);
    p.Get("wall_clearance", &o->policy.wall_clearance);
    Reader w = p.Child("reward");
    w.Get("gamma", &o->policy.reward.gamma);
    w.Get("goal_reward", &o->policy.reward.goal_reward);
    w.Get("collision_reward", &o->policy.reward.collision_reward);
    w.Get("discomfort_distance", &o->policy.reward.discomfort_distance);
    w.Get("discomfort_offset", &o->policy.reward.discomfort_offset);
    w.Get("discomfort_slope", &o->policy.reward.discomfort_slope);
    w.Get("collision_margin", &o->policy.reward.collision_margin);
    w.Finish();
    p.Finish();
  }
  r.Get("decision_period", &o->decision_period);
  r.Get("episodes_il", &o->episodes_il);
  Read(r.Child("il_scenes"), &o->il_scenes);
  {
    Reader t = r.Child("teacher");
    t.Get("obstacles_reactive", &o->teacher.obstacles_reactive);
    t.Get("radius_margin", &o->teacher.radius_margin);
    t.Get("time_horizon", &o->teacher.orca.time_horizon);
    t.Finish();
  }
  r.Get("teacher_weights", &o->teacher_weights);
  r.Get("teacher_noise", &o->teacher_noise);
  r.Get("il_epochs", &o->il_epochs);
  r.Get("il_learning_rate", &o->il_learning_rate);
  r.Get("batch_size", &o->batch_size);
  r.Get("episodes_rl", &o->episodes_rl);
  Read(r.Child("rl_scenes"), &o->rl_scenes);
  r.Get("epsilon_start", &o->epsilon_start);
  r.Get("epsilon_end", &o->epsilon_end);
  r.Get("epsilon_decay_episodes", &o->epsilon_decay_episodes);
  r.Get("replay_capacity", &o->replay_capacity);
  r.Get("batches_per_episode", &o->batches_per_episode);
  r.Get("rl_learning_rate", &o->rl_learning_rate);
  r.Get("target_update_episodes", &o->target_update_episodes);
  r.Get("keep_il_samples", &o->keep_il_samples);
  r.Get("free_space_fraction", &o->free_space_fraction);
  r.Get("feature_set", &o->feature_set);
  r.Get("corridor_fraction", &o->corridor_fraction);
  Read(r.Child("corridor_scenes"), &o->corridor_scenes);
  r.Get("training_sensing_range", &o->training_sensing_range);
  r.Get("rl_sensing_range", &o->rl_sensing_range);
  r.Get("validation_every", &o->validation_every);
  r.Get("validation_episodes", &o->validation_episodes);
  r.Finish();
}

// --- Learning-curve outputs.

void WriteCsv(const std::vector<stwp::CadrlCurvePoint>& curve, const std::string& path) {
  std::ofstream f(path);
  if (!f) throw InputError(path, "curve csv", "", "cannot open for writing");
  f << "phase,step,loss,success_rate,collision_rate,timeout_rate,mean_time_to_goal,epsilon,"
       "wall_time_s\n";
  for (const auto& p : curve) {
    f << p.phase << ',' << p.step << ',' << p.loss << ',' << p.success_rate << ','
      << p.collision_rate << ',' << p.timeout_rate << ',' << p.mean_time_to_goal << ',' << p.epsilon
      << ',' << p.wall_time_s << '\n';
  }
}

struct Series {
  std::string label, color;
  std::vector<std::pair<double, double>> xy;
  bool dots = false;
};

// One panel with axes, ticks and polylines; the x range from the data. legend_at places the
// legend between the top (0) and the bottom (1) of the panel.
void Panel(std::ostringstream& svg, double x0, double y0, double w, double h,
           const std::string& title, const std::string& xlabel, const std::vector<Series>& series,
           double ymin, double ymax, double legend_at) {
  double xmin = 1e300, xmax = -1e300;
  for (const Series& s : series) {
    for (const auto& [x, y] : s.xy) {
      (void)y;
      xmin = std::min(xmin, x);
      xmax = std::max(xmax, x);
    }
  }
  if (!(xmax > xmin)) {
    xmin = 0.0;
    xmax = std::max(1.0, xmax);
  }
  const auto px = [&](double x) { return x0 + (x - xmin) / (xmax - xmin) * w; };
  const auto py = [&](double y) { return y0 + h - (y - ymin) / (ymax - ymin) * h; };
  svg << "<rect x='" << x0 << "' y='" << y0 << "' width='" << w << "' height='" << h
      << "' fill='none' stroke='#333'/>\n";
  svg << "<text x='" << x0 + w / 2 << "' y='" << y0 - 8 << "' text-anchor='middle' font-size='14'>"
      << title << "</text>\n";
  svg << "<text x='" << x0 + w / 2 << "' y='" << y0 + h + 32
      << "' text-anchor='middle' font-size='12'>" << xlabel << "</text>\n";
  for (int i = 0; i <= 4; ++i) {
    const double yv = ymin + (ymax - ymin) * i / 4.0, xv = xmin + (xmax - xmin) * i / 4.0;
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3g", yv);
    svg << "<text x='" << x0 - 4 << "' y='" << py(yv) + 4 << "' text-anchor='end' font-size='10'>"
        << buf << "</text>\n";
    svg << "<line x1='" << x0 << "' x2='" << x0 + w << "' y1='" << py(yv) << "' y2='" << py(yv)
        << "' stroke='#ddd'/>\n";
    std::snprintf(buf, sizeof buf, "%.4g", xv);
    svg << "<text x='" << px(xv) << "' y='" << y0 + h + 14
        << "' text-anchor='middle' font-size='10'>" << buf << "</text>\n";
  }
  for (const Series& s : series) {
    if (s.xy.empty()) continue;
    if (s.dots) {
      for (const auto& [x, y] : s.xy) {
        svg << "<circle cx='" << px(x) << "' cy='" << py(y) << "' r='3' fill='" << s.color
            << "'/>\n";
      }
    } else {
      svg << "<polyline fill='none' stroke='" << s.color << "' stroke-width='1.5' points='";
      for (const auto& [x, y] : s.xy) svg << px(x) << ',' << py(y) << ' ';
      svg << "'/>\n";
    }
  }
  int entries = 0;
  for (const Series& s : series) entries += s.xy.empty() ? 0 : 1;
  const double ly = y0 + 4 + legend_at * (h - 14 * entries - 14);
  svg << "<rect x='" << x0 + 4 << "' y='" << ly << "' width='210' height='" << 14 * entries + 6
      << "' fill='white' fill-opacity='0.85' stroke='#ccc'/>\n";
  int legend = 0;
  for (const Series& s : series) {
    if (s.xy.empty()) continue;
    svg << "<text x='" << x0 + 8 << "' y='" << ly + 14 + 14 * legend << "' font-size='11' fill='"
        << s.color << "'>" << s.label << "</text>\n";
    ++legend;
  }
}

void WriteSvg(const std::vector<stwp::CadrlCurvePoint>& curve, const std::string& path) {
  Series il{"IL: mean minibatch MSE", "#1f77b4", {}, false};
  Series rl_loss{"RL: mean minibatch MSE", "#1f77b4", {}, false};
  Series rl_success{"RL episodes: success (per 50)", "#2ca02c", {}, false};
  Series rl_collision{"RL episodes: collision (per 50)", "#d62728", {}, false};
  Series val_success{"validation: success", "#000000", {}, true};
  Series val_collision{"validation: collision", "#ff7f0e", {}, true};
  double max_loss = 1e-6, max_rl_loss = 1e-6;
  for (const auto& p : curve) {
    if (p.phase == "il") {
      il.xy.emplace_back(p.step, p.loss);
      max_loss = std::max(max_loss, p.loss);
    } else if (p.phase == "rl") {
      rl_success.xy.emplace_back(p.step, p.success_rate);
      rl_collision.xy.emplace_back(p.step, p.collision_rate);
      rl_loss.xy.emplace_back(p.step, p.loss);
      max_rl_loss = std::max(max_rl_loss, p.loss);
    } else if (p.phase == "validation") {
      val_success.xy.emplace_back(p.step, p.success_rate);
      val_collision.xy.emplace_back(p.step, p.collision_rate);
    }
  }
  std::ostringstream svg;
  svg << "<svg xmlns='http://www.w3.org/2000/svg' width='1260' height='380' "
         "font-family='sans-serif'>\n<rect width='100%' height='100%' fill='white'/>\n";
  Panel(svg, 60, 40, 340, 280, "Imitation of ORCA", "epoch", {il}, 0.0, max_loss * 1.05, 0.1);
  Panel(svg, 470, 40, 340, 280, "RL: episode outcomes", "RL episode",
        {rl_success, rl_collision, val_success, val_collision}, 0.0, 1.0, 0.45);
  Panel(svg, 880, 40, 340, 280, "RL: value loss", "RL episode", {rl_loss}, 0.0, max_rl_loss * 1.05,
        1.0);
  svg << "</svg>\n";
  std::ofstream f(path);
  if (!f) throw InputError(path, "curve svg", "", "cannot open for writing");
  f << svg.str();
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Trains the CADRL value network: ORCA imitation, then value-based RL"};
  stwp::CadrlTrainerOptions options;
  std::string out = "cadrl.bin";
  std::string config;
  double max_minutes = 60.0;
  std::uint64_t seed = options.seed;
  int episodes_il = options.episodes_il, episodes_rl = options.episodes_rl;
  app.add_option("--config", config, "JSON file of trainer options (see <out>.config.json)");
  auto* seed_opt = app.add_option("--seed", seed, "seed of every random choice");
  auto* il_opt = app.add_option("--episodes-il", episodes_il, "ORCA demonstration episodes");
  auto* rl_opt = app.add_option("--episodes-rl", episodes_rl, "reinforcement-learning episodes");
  std::uint32_t feature_set = options.feature_set;
  double corridor_fraction = options.corridor_fraction;
  std::string teacher_weights;
  auto* tw_opt = app.add_option("--teacher-weights", teacher_weights,
                                "imitate this CADRL weight file instead of ORCA");
  auto* fs_opt = app.add_option("--feature-set", feature_set,
                                "network inputs: 2 = pairs only (default), 3 = pairs + wall scan");
  auto* cf_opt = app.add_option("--corridor-fraction", corridor_fraction,
                                "fraction of episodes in corridor scenes (default 0 = open space "
                                "only)");
  app.add_option("--out", out, "weight file to write");
  app.add_option("--max-minutes", max_minutes, "wall-clock budget; ends RL early when hit");
  if (const auto code = stwp::experiments::ParseCommandLine(app, argc, argv)) return *code;

  try {
    if (!config.empty()) {
      std::ifstream f(config);
      if (!f) throw InputError(config, "--config", config, "cannot open");
      json j;
      try {
        f >> j;
      } catch (const json::exception& e) {
        throw InputError(config, "<json>", "", std::string("malformed JSON: ") + e.what());
      }
      Read(j, config, &options);
    }
    // Command-line flags override the configuration file.
    if (seed_opt->count()) options.seed = seed;
    if (il_opt->count()) options.episodes_il = episodes_il;
    if (rl_opt->count()) options.episodes_rl = episodes_rl;
    if (fs_opt->count()) options.feature_set = feature_set;
    if (tw_opt->count()) options.teacher_weights = teacher_weights;
    if (cf_opt->count()) options.corridor_fraction = corridor_fraction;
    ValidateOrThrow(options, config, "options");

    std::string command;
    for (int i = 0; i < argc; ++i) command += (i ? " " : "") + std::string(argv[i]);
    json cfg = ToJson(options);
    cfg["command"] = command;
    cfg["max_minutes"] = max_minutes;
    {
      std::ofstream f(out + ".config.json");
      if (!f) throw InputError(out + ".config.json", "config", "", "cannot open for writing");
      f << cfg.dump(2) << "\n";
    }
    const stwp::Budget budget(60.0 * max_minutes);
    const auto progress = [](const stwp::CadrlCurvePoint& p) {
      std::fprintf(stderr,
                   "[%7.1f s] %-10s %5d  loss %.5f  success %.3f  collision %.3f  timeout %.3f"
                   "  time %.2f  eps %.2f\n",
                   p.wall_time_s, p.phase.c_str(), p.step, p.loss, p.success_rate,
                   p.collision_rate, p.timeout_rate, p.mean_time_to_goal, p.epsilon);
    };
    stwp::CadrlTrainingResult r = stwp::TrainCadrl(options, budget, progress);
    r.network.Save(out);
    WriteCsv(r.curve, out + ".curve.csv");
    WriteSvg(r.curve, out + ".curve.svg");
    cfg["result"] = {{"status", stwp::ToString(r.status)},
                     {"message", r.message},
                     {"selected_at_rl_episode", r.selected_at_episode},
                     {"selected_validation_success", r.selected_validation_success},
                     {"il_samples", r.il_samples},
                     {"il_demonstrations_kept", r.il_demonstrations_kept},
                     {"il_teacher_success", r.il_teacher_success},
                     {"rl_episodes_run", r.rl_episodes_run},
                     {"il_time_s", r.il_time_s},
                     {"rl_time_s", r.rl_time_s},
                     {"validation_time_s", r.validation_time_s},
                     {"total_time_s", r.total_time_s}};
    std::ofstream f(out + ".config.json");
    f << cfg.dump(2) << "\n";
    std::cout << "wrote " << out << " (selected at RL episode " << r.selected_at_episode
              << ", validation success " << r.selected_validation_success << "; "
              << stwp::ToString(r.status) << ", " << r.total_time_s << " s)\n";
  } catch (const std::exception& e) {
    return stwp::experiments::ExitCodeFor("stwp-train-cadrl", e);
  }
  return stwp::experiments::kExitDone;
}
