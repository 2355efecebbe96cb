// The arena-rosnav scenario formats as upstream files write them (classic "scenarios", the
// newer task-generator "obstacles" / "robots", arena-tools' "pedsim_agents"): every key
// upstream uses, the scene each snippet describes, the lenient / strict rule for unknown keys
// and approximations, and value errors naming file, field and value.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "stwp/sim/scenario.hpp"

namespace stwp {
namespace {

// The one-liner a caller with a --strict flag writes.
ScenarioLoadOptions Strict() { return ScenarioLoadOptions{true}; }

std::vector<std::string> Fields(const ScenarioFile& f) {
  std::vector<std::string> out;
  for (const ScenarioWarning& w : f.warnings) out.push_back(w.field);
  return out;
}

// Every key of the classic format, in the layout arena-rosnav writes (3-D points, relative
// waypoints, "type": "circle", "lin_v").
const char* kClassic = R"({
  "scenarios": [
    {
      "scene_name": "hall", "repeats": 4, "lin_v": 0.14,
      "dynamic_obstacles": {
        "dynamic_obs_0": {
          "obstacle_radius": 0.5, "linear_velocity": 0.2, "type": "circle",
          "start_pos": [2, 3, 0], "waypoints": [[1, 0, 0], [1, 2, 0]],
          "is_waypoint_relative": true, "mode": "loop", "triggers": ["watcher_1"]
        },
        "dynamic_obs_1": {
          "obstacle_radius": 0.3, "linear_velocity": 0.6,
          "start_pos": [-1, -1], "waypoints": [[4, -1]],
          "is_waypoint_relative": false, "mode": "once"
        }
      },
      "static_obstacles": {
        "static_obs_0": {"shape": "circle", "x": 4, "y": 5, "radius": 0.2},
        "static_obs_1": {"shape": "polygon", "vertices": [[2, 0.4], [2, 0.5], [5, 0.5], [5, 0.4]]}
      },
      "robot": {"start_pos": [0.0, 0.1, 0.2], "goal_pos": [4, 8, 0]},
      "watchers": {"watcher_1": {"pos": [1, 1], "range": 1.5}}
    },
    {
      "scene_name": "off", "repeats": 0,
      "dynamic_obstacles": {}, "static_obstacles": {},
      "robot": {"start_pos": [0, 0, 0], "goal_pos": [1, 1, 0]}
    }
  ]
})";

TEST(ScenarioFormatsTest, ClassicFileLoadsToTheSceneItDescribes) {
  const ScenarioFile f = ParseScenarioFile(kClassic, "classic.json");
  EXPECT_EQ(f.format, ScenarioFormat::kArenaClassic);
  // the "off" scene (repeats 0) is arena-rosnav's way of disabling one: dropped with a warning
  ASSERT_EQ(f.scenarios.size(), 1u);
  ASSERT_EQ(f.warnings.size(), 1u);
  EXPECT_EQ(f.warnings[0].field, "scenarios[1].repeats");
  const Scenario& s = f.scenarios[0];
  EXPECT_EQ(s.name, "hall");
  EXPECT_EQ(s.repeats, 4);
  EXPECT_EQ(s.start, Vec2(0.0, 0.1));
  EXPECT_DOUBLE_EQ(s.start_yaw, 0.2);
  EXPECT_EQ(s.goal, Vec2(4, 8));
  ASSERT_EQ(s.dynamic_obstacles.size(), 2u);
  const DynamicObstacle& a = s.dynamic_obstacles[0];
  EXPECT_EQ(a.name, "dynamic_obs_0");
  EXPECT_DOUBLE_EQ(a.radius, 0.5);
  EXPECT_DOUBLE_EQ(a.speed, 0.2);
  EXPECT_EQ(a.path, (std::vector<Vec2>{Vec2(2, 3), Vec2(3, 3), Vec2(3, 5)}));
  EXPECT_EQ(a.mode, MotionMode::kLoop);
  EXPECT_EQ(a.triggers, std::vector<std::string>{"watcher_1"});
  const DynamicObstacle& b = s.dynamic_obstacles[1];
  EXPECT_EQ(b.path, (std::vector<Vec2>{Vec2(-1, -1), Vec2(4, -1)}));
  EXPECT_EQ(b.mode, MotionMode::kOnce);
  EXPECT_TRUE(b.triggers.empty());
  ASSERT_EQ(s.static_circles.size(), 1u);
  EXPECT_EQ(s.static_circles[0].center, Vec2(4, 5));
  EXPECT_DOUBLE_EQ(s.static_circles[0].radius, 0.2);
  ASSERT_EQ(s.static_polygons.size(), 1u);
  EXPECT_EQ(s.static_polygons[0].vertices.size(), 4u);
  EXPECT_EQ(s.static_polygons[0].vertices[2], Vec2(5, 0.5));
  ASSERT_EQ(s.watchers.size(), 1u);
  EXPECT_EQ(s.watchers[0].pos, Vec2(1, 1));
  EXPECT_DOUBLE_EQ(s.watchers[0].range, 1.5);
  // in strict mode the disabled scene is an error naming it
  try {
    ParseScenarioFile(kClassic, "classic.json", Strict());
    ADD_FAILURE() << "strict mode accepted a disabled scene";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "scenarios[1].repeats");
    EXPECT_EQ(e.value(), "0");
  }
}

TEST(ScenarioFormatsTest, ClassicBodyTypeOtherThanCircleIsADiscWithAWarning) {
  std::string text = kClassic;
  const std::string from = R"("type": "circle")";
  text.replace(text.find(from), from.size(), R"("type": "polygon")");
  const ScenarioFile f = ParseScenarioFile(text, "t.json");
  ASSERT_EQ(f.scenarios.size(), 1u);
  EXPECT_DOUBLE_EQ(f.scenarios[0].dynamic_obstacles[0].radius, 0.5);
  EXPECT_EQ(Fields(f), (std::vector<std::string>{"scenarios[0].dynamic_obstacles.dynamic_obs_0.type",
                                                 "scenarios[1].repeats"}));
  EXPECT_EQ(f.warnings[0].value, "\"polygon\"");
  try {
    ParseScenarioFile(text, "t.json", Strict());
    ADD_FAILURE() << "strict mode accepted body type polygon";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "scenarios[0].dynamic_obstacles.dynamic_obs_0.type");
  }
  // a body type that is not a string is a wrong value, in either mode
  text.replace(text.find(R"("polygon")"), 9, "7");
  EXPECT_THROW(ParseScenarioFile(text, "t.json"), InputError);
}

TEST(ScenarioFormatsTest, ClassicUnknownKeysWarnOncePerKeyAndFile) {
  // "colour" on both obstacles and "height" on a watcher: two keys, two warnings.
  const std::string text = R"({"scenarios": [{
      "scene_name": "s", "robot": {"start_pos": [0, 0], "goal_pos": [5, 0]},
      "dynamic_obstacles": {
        "a": {"obstacle_radius": 0.3, "linear_velocity": 0.3, "start_pos": [1, 1],
              "waypoints": [[2, 2]], "is_waypoint_relative": false, "mode": "yoyo",
              "colour": "red"},
        "b": {"obstacle_radius": 0.3, "linear_velocity": 0.3, "start_pos": [3, 1],
              "waypoints": [[4, 2]], "is_waypoint_relative": false, "mode": "yoyo",
              "colour": "blue"}},
      "watchers": {"w": {"pos": [0, 0], "range": 1, "height": 2}}}]})";
  std::vector<ScenarioWarning> seen;
  ScenarioLoadOptions o;
  o.on_warning = [&seen](const ScenarioWarning& w) { seen.push_back(w); };
  const std::vector<Scenario> s = ParseScenarios(text, "u.json", o);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].dynamic_obstacles.size(), 2u);
  ASSERT_EQ(seen.size(), 2u);  // watchers are read first (triggers refer to them)
  EXPECT_EQ(seen[0].field, "scenarios[0].watchers.w.height");
  EXPECT_EQ(seen[1].field, "scenarios[0].dynamic_obstacles.a.colour");
  EXPECT_EQ(seen[1].value, "\"red\"");
  EXPECT_NE(seen[1].ToString().find("u.json: field 'scenarios[0].dynamic_obstacles.a.colour'"),
            std::string::npos);
  try {
    ParseScenarios(text, "u.json", Strict());
    ADD_FAILURE() << "strict mode accepted an unknown key";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "u.json");
    EXPECT_EQ(e.field(), "scenarios[0].watchers.w.height");
    EXPECT_NE(std::string(e.what()).find("unknown field"), std::string::npos);
  }
}

TEST(ScenarioFormatsTest, MisspelledScenariosKeyOfTheUpstreamExampleIsRead) {
  const std::string text = R"({"scenerios": [{"scene_name": "s", "repeats": 2,
      "robot": {"start_pos": [0, 0, 0], "goal_pos": [3, 4, 0]}, "dynamic_obstacles": {},
      "static_obstacles": {}}]})";
  const ScenarioFile f = ParseScenarioFile(text, "e.json");
  ASSERT_EQ(f.scenarios.size(), 1u);
  EXPECT_EQ(f.scenarios[0].goal, Vec2(3, 4));
  EXPECT_EQ(Fields(f), std::vector<std::string>{"scenerios"});
  EXPECT_THROW(ParseScenarioFile(text, "e.json", Strict()), InputError);
}

// The task generator's format with every key its files use.
const char* kTasks = R"({
  "format": "arena-tools",
  "map": "arena_corridor",
  "resets": 7,
  "robots": [
    {"start": [1.0, 2.0, 0.5], "goal": [9.0, 2.0, 0.0]},
    {"start": [1.0, 4.0, 0.0], "goal": [9.0, 4.0, 0.0]}
  ],
  "obstacles": {
    "static": [{"name": "s1", "model": "shelf", "pos": [5.0, 5.0, -0.5]}],
    "interactive": [{"name": "i1", "model_path": "obstacles/shelf.yaml", "angle": 0.0,
                     "pos": [6.0, 6.0]}],
    "dynamic": [
      {"name": "0", "id": 0, "type": "adult", "model": "actor1", "pos": [3, 1, 0],
       "waypoints": [[3, 5, 0], [6, 5, 0]], "waypoint_mode": 0, "vmax": 0.6,
       "number_of_peds": 1, "start_up_mode": "default", "wait_time": 0.0,
       "trigger_zone_radius": 0.0, "chatting_probability": 0.0, "tell_story_probability": 0.0,
       "group_talking_probability": 0.0, "talking_and_walking_probability": 0.0,
       "requesting_service_probability": 0.0, "requesting_guide_probability": 0.0,
       "requesting_follower_probability": 0.0, "max_talking_distance": 5.0,
       "max_servicing_radius": 5.0, "talking_base_time": 10.0, "tell_story_base_time": 0.0,
       "group_talking_base_time": 10.0, "talking_and_walking_base_time": 6.0,
       "receiving_service_base_time": 20.0, "requesting_service_base_time": 30.0,
       "force_factor_desired": 1.0, "force_factor_obstacle": 1.0, "force_factor_social": 5.0,
       "force_factor_robot": 0.0, "yaml_file": "/home/someone/person.model.yaml"},
      {"name": 12, "type": "human/elder", "pos": [8, 8, 0], "waypoints": [[8, 1, 0]],
       "waypoint_mode": 1},
      {"name": "12", "pos": [0, 8, 0], "waypoints": []}
    ]
  }
})";

TEST(ScenarioFormatsTest, TaskFormatLoadsAgentsAndTheFirstRobot) {
  ScenarioLoadOptions o;
  o.agent_radius = 0.35;
  o.agent_speed = 0.4;
  const ScenarioFile f = ParseScenarioFile(kTasks, "dir/default.json", o);
  EXPECT_EQ(f.format, ScenarioFormat::kArenaTasks);
  ASSERT_EQ(f.scenarios.size(), 1u);
  const Scenario& s = f.scenarios[0];
  EXPECT_EQ(s.name, "default");
  EXPECT_EQ(s.map, "");  // a world name, not a map file: the caller supplies the map
  EXPECT_EQ(s.repeats, 7);
  EXPECT_EQ(s.start, Vec2(1, 2));
  EXPECT_DOUBLE_EQ(s.start_yaw, 0.5);
  EXPECT_EQ(s.goal, Vec2(9, 2));
  EXPECT_TRUE(s.static_circles.empty());
  EXPECT_TRUE(s.static_polygons.empty());
  EXPECT_TRUE(s.watchers.empty());
  ASSERT_EQ(s.dynamic_obstacles.size(), 3u);
  const DynamicObstacle& a = s.dynamic_obstacles[0];
  EXPECT_EQ(a.name, "0");
  EXPECT_DOUBLE_EQ(a.radius, 0.35);
  EXPECT_DOUBLE_EQ(a.speed, 0.6);
  EXPECT_EQ(a.path, (std::vector<Vec2>{Vec2(3, 1), Vec2(3, 5), Vec2(6, 5)}));
  EXPECT_EQ(a.mode, MotionMode::kLoop);
  EXPECT_TRUE(a.triggers.empty());
  const DynamicObstacle& b = s.dynamic_obstacles[1];
  EXPECT_EQ(b.name, "12");
  EXPECT_DOUBLE_EQ(b.speed, 0.4);  // no vmax
  EXPECT_EQ(b.path, (std::vector<Vec2>{Vec2(8, 8), Vec2(8, 1)}));
  const DynamicObstacle& c = s.dynamic_obstacles[2];
  EXPECT_EQ(c.name, "12#2");
  EXPECT_EQ(c.path, (std::vector<Vec2>{Vec2(0, 8), Vec2(0, 8)}));  // stands still
  EXPECT_EQ(c.PositionAt(5.0), Vec2(0, 8));
  // each approximation once, in file order
  EXPECT_EQ(Fields(f), (std::vector<std::string>{
                           "robots", "obstacles.dynamic[0].start_up_mode",
                           "obstacles.dynamic[0]", "obstacles.dynamic[1].vmax",
                           "obstacles.dynamic[1].waypoint_mode", "obstacles.dynamic[2].waypoints",
                           "obstacles.static", "obstacles.interactive", "map",
                           "obstacles.dynamic[2].name"}));
  try {
    ParseScenarioFile(kTasks, "dir/default.json", Strict());
    ADD_FAILURE() << "strict mode accepted a multi-robot scene";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "robots");
  }
}

TEST(ScenarioFormatsTest, TaskFormatMinimalFileAndUnknownKeys) {
  const std::string text = R"({"robots": [{"start": [0, 0], "goal": [2, 3]}],
      "obstacles": {"dynamic": [{"name": "p", "pos": [1, 1], "vmax": 0.2, "hat": 1,
                                 "waypoints": [[1, 2], [2, 2]]},
                                {"name": "q", "pos": [2, 1], "vmax": 0.2, "hat": 2,
                                 "waypoints": [[2, 2]]}],
                    "moving_walls": []}})";
  const ScenarioFile f = ParseScenarioFile(text, "m.json");
  ASSERT_EQ(f.scenarios.size(), 1u);
  EXPECT_EQ(f.scenarios[0].repeats, 1);
  EXPECT_EQ(f.scenarios[0].goal, Vec2(2, 3));
  EXPECT_EQ(f.scenarios[0].dynamic_obstacles.size(), 2u);
  EXPECT_EQ(Fields(f), (std::vector<std::string>{"obstacles.moving_walls",
                                                 "obstacles.dynamic[0].hat",
                                                 "obstacles.dynamic[0]"}));
}

TEST(ScenarioFormatsTest, ArenaToolsFormatLoads) {
  const std::string text = R"({
    "format": "arena-tools", "map_path": "floor/map.yaml", "resets": 0,
    "robot_position": [1.5, -2.0], "robot_goal": [7.0, 3.0],
    "static_obstacles": [{"name": "11", "pos": [2.0, 2.0], "angle": 3.142,
                          "model_path": "obstacles/shelf.yaml"}],
    "pedsim_agents": [
      {"name": "0", "id": 0, "type": "forklift", "pos": [4.0, 0.0],
       "waypoints": [[4.0, 6.0], [0.0, 6.0]], "waypoint_mode": 0, "vmax": 1.0,
       "number_of_peds": 3, "yaml_file": "dynamic_obstacles/big_forklift.model.yaml"}
    ]
  })";
  const ScenarioFile f = ParseScenarioFile(text, "tools.json");
  EXPECT_EQ(f.format, ScenarioFormat::kArenaTools);
  ASSERT_EQ(f.scenarios.size(), 1u);
  const Scenario& s = f.scenarios[0];
  EXPECT_EQ(s.name, "tools");
  EXPECT_EQ(s.start, Vec2(1.5, -2.0));
  EXPECT_EQ(s.goal, Vec2(7, 3));
  EXPECT_EQ(s.repeats, 1);
  ASSERT_EQ(s.dynamic_obstacles.size(), 1u);
  EXPECT_DOUBLE_EQ(s.dynamic_obstacles[0].speed, 1.0);
  EXPECT_EQ(s.dynamic_obstacles[0].path,
            (std::vector<Vec2>{Vec2(4, 0), Vec2(4, 6), Vec2(0, 6)}));
  EXPECT_EQ(Fields(f), (std::vector<std::string>{"pedsim_agents[0]",
                                                 "pedsim_agents[0].number_of_peds", "static_obstacles",
                                                 "map_path", "resets"}));
}

TEST(ScenarioFormatsTest, NewerFormatValueErrorsNameFileFieldAndValue) {
  struct Row {
    std::string text;
    std::string field;
    std::string value;
  };
  const std::string robot = R"("robots": [{"start": [0, 0], "goal": [1, 1]}])";
  const std::vector<Row> rows = {
      {R"({"robots": [{"start": ["X", "Y"], "goal": [1, 1]}]})", "robots[0].start[0]", "\"X\""},
      {R"({"robots": []})", "robots", "[]"},
      {R"({"robots": [{"start": [0, 0]}]})", "robots[0].goal", ""},
      {"{" + robot + R"(, "resets": "<AMOUNT OF RESETS>"})", "resets", "\"<AMOUNT OF RESETS>\""},
      {"{" + robot + R"(, "obstacles": {"dynamic": [{"pos": [0, 0], "vmax": -1}]}})",
       "obstacles.dynamic[0].vmax", "-1"},
      {"{" + robot + R"(, "obstacles": {"dynamic": [{"pos": [0, "a"]}]}})",
       "obstacles.dynamic[0].pos[1]", "\"a\""},
      {"{" + robot + R"(, "obstacles": {"dynamic": [{"pos": [0, 0], "waypoint_mode": "loop"}]}})",
       "obstacles.dynamic[0].waypoint_mode", "\"loop\""},
      {"{" + robot + R"(, "obstacles": {"static": [{"model": "shelf", "pos": ["X", "Y"]}]}})",
       "obstacles.static[0].pos[0]", "\"X\""},
      {R"({"robot_position": [0, 0], "robot_goal": [1, 1], "pedsim_agents": {}})",
       "pedsim_agents", "{}"},
      {R"({"format": "arena-tools"})", "<root>", R"({"format":"arena-tools"})"},
      {R"({"repeats": 10, "type": "indoor"})", "<root>", R"({"repeats":10,"type":"indoor"})"},
  };
  for (const Row& r : rows) {
    SCOPED_TRACE(r.text);
    try {
      ParseScenarioFile(r.text, "n.json");
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.file(), "n.json");
      EXPECT_EQ(e.field(), r.field) << e.what();
      EXPECT_EQ(e.value(), r.value) << e.what();
    }
  }
}

TEST(ScenarioFormatsTest, OptionsAreValidated) {
  ScenarioLoadOptions o;
  std::string why;
  EXPECT_TRUE(o.IsValid(&why));
  o.agent_radius = 0.0;
  EXPECT_FALSE(o.IsValid(&why));
  EXPECT_NE(why.find("agent_radius"), std::string::npos);
  EXPECT_THROW(ParseScenarioFile(kTasks, "x.json", o), InputError);
}

}  // namespace
}  // namespace stwp
