// stwp-refine: refines one B-spline problem (or a directory of them) with the Ceres or the
// Ipopt back-end and prints one JSON object per problem; a directory ends with a summary
// line. `--generate DIR` writes problems of the EGO-Planner benchmark's kind instead.
//   stwp-refine --problem FILE.json --backend ceres|ipopt [--repeat N] [--solver NAME]
//   stwp-refine --generate DIR --count 200 --seed S --map map1/map.yaml
#include <time.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "generate.hpp"
#include "picture.hpp"
#include "../common/exit_codes.hpp"
#include "stwp/backend/ceres_refiner.hpp"
#include "stwp/backend/ipopt_refiner.hpp"
#include "stwp/backend/problem_io.hpp"
#include "stwp/core/budget.hpp"
#include "stwp/core/stats.hpp"
#include "stwp/core/validation.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace stwp;
using namespace stwp::backend;

json Costs(const TermCosts& c) {
  return {{"smoothness", c.smoothness},
          {"static_collision", c.static_collision},
          {"esdf_clearance", c.esdf_clearance},
          {"dynamic_clearance", c.dynamic_clearance},
          {"velocity", c.velocity},
          {"acceleration", c.acceleration},
          {"fitness", c.fitness},
          {"total", c.total()}};
}

struct RunSettings {
  std::string backend = "ceres";
  std::string solver;
  int repeat = 1;
  std::string static_model = "pairs";
  bool print_points = true;
  std::string picture;  ///< PNG of a single problem's result
  // Overrides of the defaults (unset: < 0).
  int max_iterations = -1;
  double function_tolerance = -1, gradient_tolerance = -1;
  int lbfgs_rank = -1;
  std::string sparse_library;
  std::string blocks;
  int group_points = -1;
  int max_rebounds = -1, max_doublings = -1;
  double dynamic_activation = -1;
  double astar_weight = -1;
  double w_smoothness = -1, w_collision = -1, w_feasibility = -1, w_dynamic = -1;
};

std::unique_ptr<BsplineRefiner> MakeRefiner(const RunSettings& s) {
  RefineOptions refine;
  if (!StaticCollisionModelFromString(s.static_model, &refine.static_model)) {
    throw InputError("<flags>", "--static-model", s.static_model, "expected pairs | esdf");
  }
  if (s.astar_weight >= 0) refine.pairs.heuristic_weight = s.astar_weight;
  if (s.w_smoothness >= 0) refine.weights.smoothness = s.w_smoothness;
  if (s.w_collision >= 0) {
    refine.weights.static_collision = s.w_collision;
    refine.weights.esdf_clearance = s.w_collision;
  }
  if (s.w_feasibility >= 0) {
    refine.weights.velocity = s.w_feasibility;
    refine.weights.acceleration = s.w_feasibility;
  }
  if (s.w_dynamic >= 0) refine.weights.dynamic_clearance = s.w_dynamic;
  if (s.max_rebounds >= 0) refine.max_rebounds = s.max_rebounds;
  if (s.dynamic_activation >= 0) refine.dynamic_activation = s.dynamic_activation;
  if (s.max_doublings >= 0) refine.max_weight_doublings = s.max_doublings;
  if (s.backend == "ceres") {
    CeresRefiner::Options o;
    o.refine = refine;
    if (!s.solver.empty() && !CeresMethodFromString(s.solver, &o.method)) {
      throw InputError("<flags>", "--solver", s.solver,
                       "expected dense_qr | dense_normal_cholesky | sparse_normal_cholesky | "
                       "lbfgs | gradient_lbfgs");
    }
    if (s.max_iterations >= 0) o.max_iterations = s.max_iterations;
    if (s.function_tolerance >= 0) o.function_tolerance = s.function_tolerance;
    if (s.gradient_tolerance >= 0) o.gradient_tolerance = s.gradient_tolerance;
    if (s.lbfgs_rank >= 0) o.lbfgs_rank = s.lbfgs_rank;
    if (!s.sparse_library.empty()) o.sparse_library = s.sparse_library;
    if (!s.blocks.empty() && !CeresBlockLayoutFromString(s.blocks, &o.block_layout)) {
      throw InputError("<flags>", "--blocks", s.blocks, "expected term | window | group");
    }
    if (s.group_points >= 0) o.group_points = s.group_points;
    ValidateOrThrow(o, "<flags>", "options");
    return std::make_unique<CeresRefiner>(o);
  }
  if (s.backend == "ipopt") {
    IpoptRefiner::Options o;
    o.refine = refine;
    if (s.solver == "limited-memory" || s.solver == "lbfgs") {
      o.exact_hessian = false;
    } else if (!s.solver.empty() && s.solver != "exact") {
      throw InputError("<flags>", "--solver", s.solver, "expected exact | limited-memory");
    }
    if (s.max_iterations >= 0) o.max_iterations = s.max_iterations;
    ValidateOrThrow(o, "<flags>", "options");
    return std::make_unique<IpoptRefiner>(o);
  }
  throw InputError("<flags>", "--backend", s.backend, "expected ceres | ipopt");
}

struct Outcome {
  bool usable = false;
  bool collision_free = false;
  bool refined_collision_free = false;
  double time_ms = 0.0;
  double cpu_time_ms = 0.0;
  double solver_time_ms = 0.0;
  int iterations = 0;
  double smoothness = 0.0;
};

json RunOne(const std::string& path, BsplineRefiner* refiner, const RunSettings& s,
            StaticMapCache* cache, Outcome* outcome) {
  const LoadedProblem loaded = LoadRefineProblem(path, cache);
  std::vector<double> total_ms, solver_ms, pairs_ms, check_ms, cpu_ms;
  RefineResult result;
  for (int r = 0; r < s.repeat; ++r) {
    const double cpu0 = ThreadCpuSeconds();
    result = refiner->Refine(loaded.problem);
    cpu_ms.push_back(1e3 * (ThreadCpuSeconds() - cpu0));
    total_ms.push_back(1e3 * result.total_time_s);
    solver_ms.push_back(1e3 * result.solve_time_s);
    pairs_ms.push_back(1e3 * result.pairs_time_s);
    check_ms.push_back(1e3 * result.check_time_s);
  }
  if (!s.picture.empty()) refine::WriteRefinePicture(loaded.problem, result, s.picture);
  const TrajectoryCheck refined_check =
      CheckTrajectory(result.refined, loaded.problem, refiner->refine_options().check);
  json out;
  out["problem"] = path;
  out["backend"] = result.backend;
  out["solver"] = result.solver;
  out["status"] = ToString(result.status);
  out["solver_status"] = ToString(result.solver_status);
  out["message"] = result.message;
  out["repeats"] = s.repeat;
  out["time_ms"] = Percentile(total_ms, 0.5);
  out["cpu_time_ms"] = Percentile(cpu_ms, 0.5);
  out["solver_time_ms"] = Percentile(solver_ms, 0.5);
  out["pairs_time_ms"] = Percentile(pairs_ms, 0.5);
  out["check_time_ms"] = Percentile(check_ms, 0.5);
  out["iterations"] = result.iterations;
  out["solves"] = result.solves;
  out["rebounds"] = result.rebounds;
  out["weight_doublings"] = result.weight_doublings;
  out["pairs"] = result.num_pairs;
  out["initial_cost"] = Costs(result.initial_cost);
  out["final_cost"] = Costs(result.final_cost);
  out["worst_violation"] = result.violation.worst();
  out["violation"] = {{"pair_m", result.violation.pair},
                      {"dynamic_m", result.violation.dynamic},
                      {"velocity_mps", result.violation.velocity},
                      {"acceleration_mps2", result.violation.acceleration}};
  out["collision_free"] = result.check.collision_free();
  out["within_limits"] = result.check.within_limits();
  out["refined_collision_free"] = refined_check.collision_free();
  out["min_wall_clearance"] = result.check.min_wall_clearance;
  out["retimed"] = result.retimed;
  out["ts"] = result.spline.ts();
  if (s.print_points) {
    json cps = json::array();
    const Eigen::Matrix2Xd& q = result.spline.control_points();
    for (int j = 0; j < q.cols(); ++j) cps.push_back({q(0, j), q(1, j)});
    out["control_points"] = cps;
  }
  outcome->usable = result.ok();
  outcome->collision_free = result.check.collision_free();
  outcome->refined_collision_free = refined_check.collision_free();
  outcome->time_ms = Percentile(total_ms, 0.5);
  outcome->cpu_time_ms = Percentile(cpu_ms, 0.5);
  outcome->solver_time_ms = Percentile(solver_ms, 0.5);
  outcome->iterations = result.iterations;
  outcome->smoothness = result.final_cost.smoothness;
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"stwp-refine: B-spline refinement (Ceres | Ipopt) of JSON problems"};
  std::string problem;
  RunSettings s;
  std::string generate_dir;
  refine::GeneratorOptions gen;
  bool no_points = false;
  app.add_option("--problem", problem, "problem JSON file, or a directory of them");
  app.add_option("--backend", s.backend, "ceres | ipopt")->capture_default_str();
  app.add_option("--solver", s.solver,
                 "ceres: dense_qr | dense_normal_cholesky | sparse_normal_cholesky | lbfgs | "
                 "gradient_lbfgs; ipopt: exact | limited-memory");
  app.add_option("--repeat", s.repeat, "solves per problem (time = median)")->capture_default_str();
  app.add_option("--static-model", s.static_model, "pairs | esdf")->capture_default_str();
  app.add_option("--max-iterations", s.max_iterations, "per solve (default: the refiner's)");
  app.add_option("--function-tolerance", s.function_tolerance, "Ceres function tolerance");
  app.add_option("--gradient-tolerance", s.gradient_tolerance, "Ceres gradient tolerance");
  app.add_option("--lbfgs-rank", s.lbfgs_rank, "Ceres L-BFGS memory");
  app.add_option("--sparse-library", s.sparse_library,
                 "Ceres sparse library: suite_sparse | cx_sparse | eigen_sparse");
  app.add_option("--max-rebounds", s.max_rebounds, "rebound restarts");
  app.add_option("--dynamic-activation", s.dynamic_activation,
                 "distance beyond the safe one at which a sample gets an obstacle term [m]");
  app.add_option("--max-doublings", s.max_doublings, "weight doublings after a failed check");
  app.add_option("--blocks", s.blocks,
                 "Ceres block layout: term | window | group (default group)");
  app.add_option("--group-points", s.group_points, "Ceres: control points per group block");
  app.add_option("--astar-weight", s.astar_weight, "heuristic weight of the pair A*");
  app.add_option("--w-smoothness", s.w_smoothness, "smoothness weight");
  app.add_option("--w-collision", s.w_collision, "static collision weight (pairs and ESDF)");
  app.add_option("--w-feasibility", s.w_feasibility, "velocity and acceleration weight");
  app.add_option("--w-dynamic", s.w_dynamic, "dynamic clearance weight");
  app.add_option("--picture", s.picture, "write a PNG of the (single) problem's result");
  app.add_flag("--no-points", no_points, "leave the control points out of the output");
  app.add_option("--generate", generate_dir, "write generated problems into this directory");
  app.add_option("--count", gen.count, "generated problems")->capture_default_str();
  app.add_option("--seed", gen.seed, "generator seed")->capture_default_str();
  app.add_option("--map", gen.map, "map_server YAML for --generate");
  app.add_option("--obstacles", gen.problem.obstacles, "moving obstacles per generated problem")
      ->capture_default_str();
  app.add_option("--min-length", gen.problem.min_length, "generated start-goal distance [m]")
      ->capture_default_str();
  app.add_option("--spacing", gen.problem.control_point_spacing,
                 "generated mean control-point distance [m] (sets the knot span; 0: use --ts)")
      ->capture_default_str();
  app.add_option("--ts", gen.problem.ts, "generated knot span [s] when --spacing is 0")
      ->capture_default_str();
  app.add_option("--speed-fraction", gen.problem.speed_fraction,
                 "generated initial speed (peak or constant) / v_max")
      ->capture_default_str();
  app.add_option("--max-detour", gen.problem.max_detour_ratio,
                 "generated: grid detour at most this times the straight distance");
  bool constant_speed = false;
  app.add_flag("--constant-speed", constant_speed,
               "generated initial spline at constant speed (a horizon piece) instead of "
               "rest-to-rest");
  app.add_option("--max-length", gen.problem.max_length, "generated start-goal distance [m]")
      ->capture_default_str();
  if (const auto code = stwp::experiments::ParseCommandLine(app, argc, argv)) return *code;
  gen.problem.rest_to_rest = !constant_speed;
  s.print_points = !no_points;

  try {
    if (!generate_dir.empty()) {
      const auto files = refine::GenerateProblems(gen, generate_dir);
      std::cout << json{{"generated", files.size()}, {"dir", generate_dir}}.dump() << "\n";
      return 0;
    }
    if (problem.empty()) {
      std::fprintf(stderr, "stwp-refine: give --problem FILE|DIR or --generate DIR\n");
      return stwp::experiments::kExitBadInput;
    }
    if (s.repeat < 1) throw InputError("<flags>", "--repeat", std::to_string(s.repeat), ">= 1");
    auto refiner = MakeRefiner(s);
    StaticMapCache cache;
    if (!fs::is_directory(problem)) {
      Outcome o;
      std::cout << RunOne(problem, refiner.get(), s, &cache, &o).dump() << "\n";
      return 0;
    }
    std::vector<std::string> files;
    for (const auto& e : fs::directory_iterator(problem)) {
      if (e.is_regular_file() && e.path().extension() == ".json")
        files.push_back(e.path().string());
    }
    std::sort(files.begin(), files.end());
    std::vector<double> times, cpu_times, solver_times, iterations;
    int usable = 0, collision_free = 0, refined_free = 0, errors = 0;
    for (const std::string& f : files) {
      try {
        Outcome o;
        std::cout << RunOne(f, refiner.get(), s, &cache, &o).dump() << "\n";
        times.push_back(o.time_ms);
        cpu_times.push_back(o.cpu_time_ms);
        solver_times.push_back(o.solver_time_ms);
        iterations.push_back(o.iterations);
        usable += o.usable;
        collision_free += o.collision_free;
        refined_free += o.refined_collision_free;
      } catch (const InputError& e) {
        ++errors;
        std::cout << json{{"problem", f}, {"error", e.what()}}.dump() << "\n";
      }
    }
    const int n = static_cast<int>(times.size());
    auto rate = [&](int k) { return n > 0 ? static_cast<double>(k) / n : 0.0; };
    std::cout << json{{"summary",
                       {{"dir", problem},
                        {"backend", refiner->name()},
                        {"solver", refiner->solver_name()},
                        {"problems", n},
                        {"errors", errors},
                        {"usable_rate", rate(usable)},
                        {"collision_free_rate", rate(collision_free)},
                        {"refined_collision_free_rate", rate(refined_free)},
                        {"time_ms_median", Percentile(times, 0.5)},
                        {"time_ms_p95", Percentile(times, 0.95)},
                        {"cpu_time_ms_median", Percentile(cpu_times, 0.5)},
                        {"cpu_time_ms_p95", Percentile(cpu_times, 0.95)},
                        {"solver_time_ms_median", Percentile(solver_times, 0.5)},
                        {"iterations_median", Percentile(iterations, 0.5)}}}}
                     .dump()
              << "\n";
    return errors > 0 ? stwp::experiments::kExitBadInput : stwp::experiments::kExitDone;
  } catch (const std::exception& e) {
    return stwp::experiments::ExitCodeFor("stwp-refine", e);
  }
}
