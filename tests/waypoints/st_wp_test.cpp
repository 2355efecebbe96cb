// The ST-WP generator on the built-in office map with a simple robot that tracks the mid-term
// trajectory (and drives straight at the goal at the end): it reaches the goal, replans as
// docs/waypoints.md#subgoal-selection-and-st-wp says, hands out collision-free trajectories and
// visible subgoals, is deterministic, and replans globally after repeated mid-planner failures.
#include "stwp/waypoints/st_wp.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "stwp/backend/trajectory_check.hpp"
#include "stwp/core/random.hpp"
#include "stwp/sim/office_map.hpp"

namespace stwp {
namespace {

std::shared_ptr<const StaticMap> Office() {
  static const auto map = StaticMap::Build(MakeOfficeMap(), 0.3);
  return map;
}

struct Episode {
  std::vector<WaypointReport> reports;
  std::vector<double> times;
  std::vector<Vec2> subgoals;
  bool reached = false;
  int mid_failures = 0;
  int unsafe_trajectories = 0;  // ok mid plans whose trajectory fails the check
};

// Obstacles walking back and forth along the corridor (y = 10), observed within 3.5 m.
std::vector<Obstacle> Crowd(double t, const Vec2& robot, int count) {
  std::vector<Obstacle> out;
  for (int i = 0; i < count; ++i) {
    const double x0 = 6.0 + 3.0 * i, speed = 0.4;
    const double phase = std::fmod(speed * t + 2.0 * i, 8.0);
    const double x = x0 + (phase < 4.0 ? phase : 8.0 - phase);
    Obstacle o;
    o.id = i;
    o.position = Vec2(x, 10.0 + 0.6 * ((i % 2) ? 1.0 : -1.0));
    o.velocity = Vec2(phase < 4.0 ? speed : -speed, 0.0);
    if ((o.position - robot).norm() <= 3.5) out.push_back(o);
  }
  return out;
}

Episode Drive(SpatioTemporalWaypoints* generator, int obstacles, double max_time = 90.0) {
  Episode e;
  const double dt = 0.1;
  const Vec2 goal = OfficeGoal();
  generator->Reset(Office(), OfficeStart(), goal);
  WaypointQuery q;
  q.robot.position = OfficeStart();
  for (double t = 0.0; t < max_time; t += dt) {
    q.time = t;
    q.obstacles = Crowd(t, q.robot.position, obstacles);
    const WaypointReport r = generator->Update(q);
    e.reports.push_back(r);
    e.times.push_back(t);
    e.subgoals.push_back(r.subgoal);
    if (r.mid_replanned) {
      if (!r.ok()) ++e.mid_failures;
      const MidPlanReport& mid = generator->last_mid_plan();
      if (mid.ok() && generator->last_refine().ok() && !generator->last_refine().check.ok()) {
        ++e.unsafe_trajectories;
      }
    }
    if ((q.robot.position - goal).norm() < 0.3) {
      e.reached = true;
      break;
    }
    // A perfect tracker of the mid-term trajectory (always collision-free and within the
    // limits); straight at the subgoal once that is the goal.
    const UniformBspline& traj = generator->trajectory();
    const double since = t + dt - generator->trajectory_time();
    if (!r.subgoal_is_goal && !traj.empty() && since <= traj.duration()) {
      q.robot.position = traj.Evaluate(since);
      q.robot.velocity = traj.Velocity(since);
    } else {
      const Vec2 d = r.subgoal - q.robot.position;
      const double step = std::min(d.norm(), generator->robot().v_max * dt);
      q.robot.velocity = d.norm() > 1e-9 ? Vec2(d.normalized() * step / dt) : Vec2::Zero();
      q.robot.position += q.robot.velocity * dt;
    }
    // Faces the subgoal, as a local planner turning towards it would.
    const Vec2 to_subgoal = r.subgoal - q.robot.position;
    if (to_subgoal.norm() > 0.05) q.robot.yaw = std::atan2(to_subgoal.y(), to_subgoal.x());
  }
  return e;
}

TEST(SpatioTemporalWaypoints, ReachesTheGoalAcrossTheOfficeAndReplansAsSpecified) {
  SpatioTemporalWaypoints generator;
  const Episode e = Drive(&generator, 0);
  ASSERT_TRUE(e.reached) << "stopped at " << e.subgoals.back().transpose();
  ASSERT_FALSE(e.reports.empty());
  EXPECT_TRUE(e.reports.front().global_replanned);
  EXPECT_TRUE(e.reports.front().mid_replanned);
  EXPECT_GE(generator.landmarks().size(), 2u) << "the route turns at least once";
  EXPECT_TRUE(generator.landmarks().back().position == OfficeGoal());
  EXPECT_EQ(e.mid_failures, 0);
  EXPECT_EQ(e.unsafe_trajectories, 0);
  // Mid replans at least every 0.5 s while the goal is far.
  double last_mid = 0.0;
  for (size_t k = 0; k < e.reports.size(); ++k) {
    if ((e.subgoals[k] - OfficeGoal()).norm() < 1e-9) break;  // goal phase: no mid planning
    if (e.reports[k].mid_replanned) {
      EXPECT_LE(e.times[k] - last_mid, 0.5 + 1e-6) << "at t = " << e.times[k];
      last_mid = e.times[k];
      EXPECT_FALSE(e.reports[k].planned_path.empty());
    }
  }
  // Near the goal the subgoal is the goal.
  EXPECT_TRUE(e.reports.back().subgoal_is_goal);
  EXPECT_TRUE(e.subgoals.back() == OfficeGoal());
  // Every subgoal lies in the free space of the inflated map.
  for (const Vec2& s : e.subgoals) EXPECT_TRUE(Office()->IsFree(s)) << s.transpose();
}

TEST(SpatioTemporalWaypoints, MovingObstaclesGetCheckedTrajectoriesAndTheRunIsDeterministic) {
  SpatioTemporalWaypoints a, b;
  const Episode ea = Drive(&a, 6), eb = Drive(&b, 6);
  EXPECT_TRUE(ea.reached);
  EXPECT_EQ(ea.unsafe_trajectories, 0);
  ASSERT_EQ(ea.subgoals.size(), eb.subgoals.size());
  for (size_t k = 0; k < ea.subgoals.size(); ++k) {
    ASSERT_TRUE(ea.subgoals[k] == eb.subgoals[k]) << "step " << k;
  }
  // Ablations run too: no front-end, no back-end, the final goal as the only landmark.
  for (int variant = 0; variant < 3; ++variant) {
    SpatioTemporalWaypointsOptions o;
    if (variant == 0) o.use_frontend = false;
    if (variant == 1) o.backend = StwpBackend::kNone;
    if (variant == 2) o.landmarks.final_goal_only = true;
    SpatioTemporalWaypoints g(o);
    const Episode e = Drive(&g, 0, 20.0);
    EXPECT_FALSE(e.reports.empty());
    if (variant == 2) {
      EXPECT_EQ(g.landmarks().size(), 1u);
    }
  }
}

TEST(SpatioTemporalWaypoints, TheRobotPassedAtConstructionBoundsTheTrajectories) {
  // A slower robot: every refined trajectory keeps its v_max (within the refiner's limit
  // tolerance), and so does every front-end drive segment.
  RobotParams slow;
  slow.v_max = 0.6;
  SpatioTemporalWaypointsOptions o;
  o.frontend.search.drive_speeds = {0.6, 0.36, 0.18};
  SpatioTemporalWaypoints g(o, slow);
  EXPECT_EQ(g.robot().v_max, 0.6);
  g.Reset(Office(), OfficeStart(), OfficeGoal());
  WaypointQuery q;
  q.robot.position = OfficeStart();
  int refined = 0;
  for (int k = 0; k < 5; ++k) {
    q.time = 0.5 * k;
    g.Update(q);
    for (const FrontendAction& a : g.last_frontend().actions) EXPECT_LE(a.v, 0.6 + 1e-12);
    const backend::RefineResult& r = g.last_refine();
    if (g.last_mid_plan().ok() && r.ok() && !r.spline.empty()) {
      ++refined;
      EXPECT_LE(r.spline.MaxVelocityControlNorm(),
                0.6 * (1.0 + o.ceres.refine.check.limit_tolerance) + 1e-9);
    }
  }
  EXPECT_GT(refined, 0);
}

TEST(SpatioTemporalWaypoints, RepeatedMidFailuresTriggerAGlobalReplan) {
  SpatioTemporalWaypointsOptions o;
  o.max_mid_failures = 2;
  o.min_global_replan_interval = 0.0;
  SpatioTemporalWaypoints generator(o);
  generator.Reset(Office(), OfficeStart(), OfficeGoal());
  // Obstacles closing in on the robot from every side: no trajectory can be safe.
  WaypointQuery q;
  q.robot.position = OfficeStart();
  bool global_replanned = false;
  int failures = 0;
  for (int k = 0; k < 6; ++k) {
    q.time = 0.5 * k;
    q.obstacles.clear();
    for (int i = 0; i < 8; ++i) {
      const double a = 2.0 * M_PI * i / 8.0;
      Obstacle ob;
      ob.id = i;
      ob.position = q.robot.position + 0.75 * Vec2(std::cos(a), std::sin(a));
      ob.velocity = -1.0 * Vec2(std::cos(a), std::sin(a));
      q.obstacles.push_back(ob);
    }
    const WaypointReport r = generator.Update(q);
    if (r.mid_replanned && !r.ok()) ++failures;
    if (k > 0 && r.global_replanned) global_replanned = true;
    EXPECT_TRUE(r.subgoal.allFinite());
  }
  EXPECT_GE(failures, 2);
  EXPECT_TRUE(global_replanned);
  EXPECT_GE(generator.global_replans(), 1);
}

TEST(SpatioTemporalWaypoints, RejectsBadOptionsAndMisuse) {
  SpatioTemporalWaypointsOptions o;
  o.replan_interval = 0.0;
  std::string error;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("replan_interval"), std::string::npos) << error;
  EXPECT_THROW(SpatioTemporalWaypoints{o}, InputError);
  // A field three structs deep is named by its whole path, with its value.
  o = SpatioTemporalWaypointsOptions();
  o.ceres.refine.weights.smoothness = -2.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error.rfind("SpatioTemporalWaypointsOptions.ceres.refine.weights.smoothness = -2. ",
                        0),
            0u)
      << error;
  o = SpatioTemporalWaypointsOptions();
  o.frontend.graph.slice_dt = 0.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_EQ(error.rfind("SpatioTemporalWaypointsOptions.frontend.graph.slice_dt = 0. ", 0), 0u)
      << error;
  SpatioTemporalWaypoints g;
  EXPECT_THROW(g.Update(WaypointQuery()), InputError);
  EXPECT_THROW(g.Reset(nullptr, Vec2::Zero(), Vec2::Ones()), InputError);
  // The robot is a constructor argument, validated with the options that depend on it.
  RobotParams slow;
  slow.v_max = 0.5;  // below the front-end's default first drive speed (1 m/s)
  try {
    SpatioTemporalWaypoints too_fast(SpatioTemporalWaypointsOptions(), slow);
    ADD_FAILURE() << "drive speeds above the robot's v_max were accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("drive_speeds[0]"), std::string::npos) << e.what();
  }
  RobotParams broken;
  broken.radius = -1.0;
  EXPECT_THROW((SpatioTemporalWaypoints{SpatioTemporalWaypointsOptions(), broken}), InputError);
  StwpBackend b;
  EXPECT_TRUE(StwpBackendFromString("ipopt", &b));
  EXPECT_EQ(b, StwpBackend::kIpopt);
  EXPECT_FALSE(StwpBackendFromString("gurobi", &b));
}

}  // namespace
}  // namespace stwp
