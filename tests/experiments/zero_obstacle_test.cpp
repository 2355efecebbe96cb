// The whole stack on the built-in office map with nothing moving: every waypoint generator
// with the trained CADRL must bring the robot from OfficeStart() to OfficeGoal() within the
// 180 s limit without touching a wall. A regression test for the freeze in which CADRL stopped
// for good at a door jamb (the subgoal was "visible" along a thin ray the robot's disc could
// not follow) or next to an intermediate subgoal it counted as reached.
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "stwp/core/random.hpp"
#include "stwp/local/cadrl.hpp"
#include "stwp/sim/office_map.hpp"
#include "stwp/sim/simulator.hpp"
#include "stwp/waypoints/st_wp.hpp"
#include "stwp/waypoints/waypoint_generators.hpp"

namespace stwp {
namespace {

std::unique_ptr<WaypointGenerator> Generator(const std::string& name) {
  if (name == "SUB-WP") return std::make_unique<SubsamplingWaypoints>();
  if (name == "SH-WP") return std::make_unique<SpatialHorizonWaypoints>();
  return std::make_unique<SpatioTemporalWaypoints>();
}

class ZeroObstacleOffice : public ::testing::TestWithParam<std::string> {};

TEST_P(ZeroObstacleOffice, CadrlReachesTheGoalWithoutCollisions) {
  const OccupancyGrid base = MakeOfficeMap();
  CrowdOptions crowd;
  crowd.num_obstacles = 0;
  Scenario scenario = MakeCrowdScenario(base, OfficeStart(), OfficeGoal(), crowd);
  ASSERT_TRUE(scenario.dynamic_obstacles.empty());
  const auto map = StaticMap::Build(base, scenario.robot.radius);
  SimOptions sim;
  sim.time_limit = 180.0;
  const std::unique_ptr<WaypointGenerator> generator = Generator(GetParam());
  ASSERT_EQ(generator->name(), GetParam());
  CadrlPlanner cadrl(DefaultCadrlModelPath());
  const EpisodeResult r =
      RunEpisode(scenario, map, generator.get(), &cadrl, sim, DeriveSeed(1, 0, "episode"));
  EXPECT_EQ(r.status, EpisodeStatus::kSuccess)
      << ToString(r.status) << " after " << r.time << " s, " << r.final_distance_to_goal
      << " m from the goal";
  EXPECT_EQ(r.collisions, 0);
  EXPECT_LT(r.final_distance_to_goal, 0.5 + 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Generators, ZeroObstacleOffice,
                         ::testing::Values("SUB-WP", "SH-WP", "ST-WP"),
                         [](const ::testing::TestParamInfo<std::string>& p) {
                           std::string name = p.param;
                           name.erase(name.find('-'), 1);
                           return name;
                         });

}  // namespace
}  // namespace stwp
