// TimedDelaunayGraph: slices, predicted positions, Delaunay property, point location and
// degenerate inputs.
#include "stwp/frontend/timed_delaunay_graph.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "stwp/core/random.hpp"

namespace stwp {
namespace {

Obstacle MakeObstacle(int id, Vec2 p, Vec2 v = Vec2::Zero(), double r = 0.3) {
  Obstacle o;
  o.id = id;
  o.position = p;
  o.velocity = v;
  o.radius = r;
  return o;
}

RobotState Robot(Vec2 p = Vec2::Zero(), double yaw = 0.0) {
  RobotState s;
  s.position = p;
  s.yaw = yaw;
  return s;
}

// Twice the signed area of (a, b, c).
double Orient(const Vec2& a, const Vec2& b, const Vec2& c) { return Cross(b - a, c - a); }

// True when p lies in the closed triangle (a, b, c), with a tolerance.
bool InTriangle(const Vec2& p, const Vec2& a, const Vec2& b, const Vec2& c, double eps = 1e-9) {
  const double o = Orient(a, b, c) > 0 ? 1.0 : -1.0;
  return o * Orient(a, b, p) >= -eps && o * Orient(b, c, p) >= -eps && o * Orient(c, a, p) >= -eps;
}

// Checks the empty-circumcircle property of every finite triangle of slice k by brute force.
void ExpectDelaunay(const TimedDelaunayGraph& g, int k) {
  const auto tris = g.Triangles(k);
  std::vector<Vec2> pts;
  for (int i = 0; i < static_cast<int>(g.vertices().size()); ++i) {
    if (g.Representative(i, k) == i) pts.push_back(g.Position(i, k));
  }
  for (const auto& t : tris) {
    Vec2 a = g.Position(t[0], k), b = g.Position(t[1], k), c = g.Position(t[2], k);
    if (Orient(a, b, c) < 0) std::swap(b, c);
    ASSERT_GT(Orient(a, b, c), 0.0) << "degenerate triangle";
    for (const Vec2& p : pts) {
      // In-circle determinant (positive = strictly inside for counter-clockwise a, b, c).
      const Vec2 ad = a - p, bd = b - p, cd = c - p;
      const double det = ad.squaredNorm() * Cross(bd, cd) - bd.squaredNorm() * Cross(ad, cd) +
                         cd.squaredNorm() * Cross(ad, bd);
      const double scale = ad.squaredNorm() * bd.norm() * cd.norm() + 1e-12;
      EXPECT_LE(det / scale, 1e-9) << "vertex inside a circumcircle in slice " << k;
    }
  }
}

TEST(TimedDelaunayGraphOptions, DefaultsValidAndBadFieldsNamed) {
  TimedDelaunayGraphOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error)) << error;
  o.horizon = -1.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("horizon"), std::string::npos) << error;
  o = TimedDelaunayGraphOptions();
  o.slice_dt = 5.0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("slice_dt"), std::string::npos) << error;
  o = TimedDelaunayGraphOptions();
  o.frame_points.push_back(Vec2(std::nan(""), 0.0));
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_NE(error.find("frame_points[3]"), std::string::npos) << error;
}

TEST(TimedDelaunayGraph, SlicesAndPredictedPositions) {
  TimedDelaunayGraph g;
  EXPECT_FALSE(g.built());
  const std::vector<Obstacle> obs = {MakeObstacle(7, Vec2(2.0, 1.0), Vec2(-0.5, 0.25))};
  g.Build(Robot(), Vec2(3.0, 0.0), obs, RobotParams());
  ASSERT_TRUE(g.built());
  EXPECT_EQ(g.num_slices(), 16);  // t0 and 15 slices of 0.2 s over 3 s
  EXPECT_EQ(g.num_obstacles_in_graph(), 1);
  ASSERT_EQ(g.vertices().size(), 2u + 3u + 1u);
  EXPECT_EQ(g.vertices()[0].role, GraphVertexRole::kRobot);
  EXPECT_EQ(g.vertices()[1].role, GraphVertexRole::kTarget);
  EXPECT_EQ(g.vertices()[5].role, GraphVertexRole::kObstacle);
  EXPECT_EQ(g.vertices()[5].obstacle_index, 0);
  // An obstacle vertex holds the obstacle itself; the others are points at rest.
  EXPECT_EQ(g.vertices()[5].disc.id, 7);
  EXPECT_EQ(g.vertices()[5].disc.radius, obs[0].radius);
  EXPECT_EQ(g.vertices()[5].disc.velocity, obs[0].velocity);
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(g.vertices()[i].disc.id, -1) << "vertex " << i;
    EXPECT_EQ(g.vertices()[i].disc.radius, 0.0) << "vertex " << i;
    EXPECT_EQ(g.vertices()[i].disc.velocity, Vec2::Zero()) << "vertex " << i;
  }
  for (int k = 0; k < g.num_slices(); ++k) {
    const Vec2 expected = obs[0].PositionAt(0.2 * k);
    EXPECT_NEAR((g.Position(5, k) - expected).norm(), 0.0, 1e-12);
    EXPECT_NEAR((g.Position(0, k) - Vec2::Zero()).norm(), 0.0, 1e-12);  // robot start fixed
    EXPECT_EQ(g.Dimension(k), 2);
    EXPECT_EQ(g.NumTriangulationVertices(k), 6);
    ExpectDelaunay(g, k);
  }
  EXPECT_EQ(g.SliceAt(0.0), 0);
  EXPECT_EQ(g.SliceAt(0.29), 1);
  EXPECT_EQ(g.SliceAt(0.31), 2);
  EXPECT_EQ(g.SliceAt(100.0), 15);
  EXPECT_EQ(g.SliceAt(-1.0), 0);
}

TEST(TimedDelaunayGraph, FramePointsFollowRobotHeading) {
  TimedDelaunayGraph g;
  g.Build(Robot(Vec2(1.0, 2.0), M_PI / 2), Vec2(1.0, 4.0), {}, RobotParams());
  // 1 m ahead of a robot facing +y is (1, 3); (-1, 3.5) in the robot frame is (-2.5, 1).
  EXPECT_NEAR((g.Position(2, 0) - Vec2(1.0, 3.0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((g.Position(3, 0) - Vec2(-2.5, 1.0)).norm(), 0.0, 1e-12);
  EXPECT_NEAR((g.Position(4, 0) - Vec2(4.5, 1.0)).norm(), 0.0, 1e-12);
}

TEST(TimedDelaunayGraph, TargetClippedToSensingWindowAndFarObstaclesLeftOut) {
  TimedDelaunayGraph g;
  const std::vector<Obstacle> obs = {MakeObstacle(0, Vec2(1.0, 1.0)),
                                     MakeObstacle(1, Vec2(10.0, 0.0)),
                                     MakeObstacle(2, Vec2(0.0, -3.4))};
  g.Build(Robot(), Vec2(10.0, 0.0), obs, RobotParams());
  EXPECT_TRUE(g.target_clipped());
  EXPECT_NEAR((g.target() - Vec2(3.5, 0.0)).norm(), 0.0, 1e-12);
  EXPECT_EQ(g.num_obstacles_in_graph(), 2);
  for (const GraphVertex& v : g.vertices()) EXPECT_NE(v.obstacle_index, 1);

  g.Build(Robot(), Vec2(2.0, 0.0), obs, RobotParams());
  EXPECT_FALSE(g.target_clipped());
  EXPECT_NEAR((g.target() - Vec2(2.0, 0.0)).norm(), 0.0, 1e-12);
}

TEST(TimedDelaunayGraph, RejectsNonFiniteInput) {
  TimedDelaunayGraph g;
  std::vector<Obstacle> obs = {MakeObstacle(0, Vec2(1.0, std::nan("")))};
  EXPECT_THROW(g.Build(Robot(), Vec2(2.0, 0.0), obs, RobotParams()), InputError);
  obs[0] = MakeObstacle(0, Vec2(1.0, 1.0), Vec2(INFINITY, 0.0));
  EXPECT_THROW(g.Build(Robot(), Vec2(2.0, 0.0), obs, RobotParams()), InputError);
  obs[0] = MakeObstacle(0, Vec2(1.0, 1.0), Vec2::Zero(), -0.1);
  EXPECT_THROW(g.Build(Robot(), Vec2(2.0, 0.0), obs, RobotParams()), InputError);
  EXPECT_THROW(g.Build(Robot(), Vec2(std::nan(""), 0.0), {}, RobotParams()), InputError);
  EXPECT_THROW(g.Build(Robot(Vec2::Zero(), INFINITY), Vec2(1.0, 0.0), {}, RobotParams()),
               InputError);
  TimedDelaunayGraphOptions bad;
  bad.slice_dt = 0.0;
  EXPECT_THROW(g.Build(Robot(), Vec2(1.0, 0.0), {}, RobotParams(), bad), InputError);
}

TEST(TimedDelaunayGraph, ZeroOneTwoObstacles) {
  for (int n = 0; n <= 2; ++n) {
    std::vector<Obstacle> obs;
    for (int i = 0; i < n; ++i)
      obs.push_back(MakeObstacle(i, Vec2(1.5, 0.8 * i - 0.4), Vec2(0, 0.3)));
    TimedDelaunayGraph g;
    g.Build(Robot(), Vec2(3.0, 0.0), obs, RobotParams());
    for (int k = 0; k < g.num_slices(); ++k) {
      EXPECT_EQ(g.Dimension(k), 2);
      EXPECT_GE(g.NumFiniteFaces(k), 3);
      ExpectDelaunay(g, k);
    }
    // The robot start is a vertex of slice 0: located as a vertex, with its link edges.
    std::vector<GraphEdge> edges;
    const GraphLocation loc = g.Locate(0, Vec2::Zero(), -1, &edges);
    EXPECT_EQ(loc.kind, GraphLocateKind::kVertex);
    EXPECT_EQ(loc.hint, TimedDelaunayGraph::kRobotVertex);
    EXPECT_GE(edges.size(), 2u);
    for (const GraphEdge& e : edges) {
      EXPECT_NE(e.a, 0);
      EXPECT_NE(e.b, 0);
    }
  }
}

TEST(TimedDelaunayGraph, CollinearInputIsDegenerateButUsable) {
  // No frame points, robot, target and obstacles on one line: dimension 1.
  TimedDelaunayGraphOptions opt;
  opt.frame_points.clear();
  std::vector<Obstacle> obs = {MakeObstacle(0, Vec2(1.0, 0.0)), MakeObstacle(1, Vec2(2.0, 0.0))};
  TimedDelaunayGraph g;
  g.Build(Robot(), Vec2(3.0, 0.0), obs, RobotParams(), opt);
  EXPECT_EQ(g.Dimension(0), 1);
  EXPECT_EQ(g.NumFiniteFaces(0), 0);
  EXPECT_TRUE(g.Triangles(0).empty());
  std::vector<GraphEdge> edges;
  const GraphLocation loc = g.Locate(0, Vec2(1.5, 1.0), -1, &edges);
  EXPECT_EQ(loc.kind, GraphLocateKind::kOutsideAffineHull);
  EXPECT_EQ(edges.size(), 3u);  // robot-o0, o0-o1, o1-target
  // Robot and target only (no obstacles, no frame points, target on the robot): dimension 0.
  g.Build(Robot(), Vec2::Zero(), {}, RobotParams(), opt);
  EXPECT_EQ(g.Dimension(0), 0);
  edges.clear();
  EXPECT_EQ(g.Locate(0, Vec2(1.0, 0.0), 0, &edges).kind, GraphLocateKind::kOutsideAffineHull);
  EXPECT_TRUE(edges.empty());
  EXPECT_EQ(g.Representative(1, 0), 0);
}

TEST(TimedDelaunayGraph, CoincidentPointsShareOneVertexAndKeepTheirIndices) {
  // Two obstacles at one point, one obstacle on the robot, one on the target.
  std::vector<Obstacle> obs = {MakeObstacle(10, Vec2(1.0, 1.0), Vec2(0.5, 0.0)),
                               MakeObstacle(11, Vec2(1.0, 1.0), Vec2(0.5, 0.0)),
                               MakeObstacle(12, Vec2(0.0, 0.0), Vec2(0.0, 1.0)),
                               MakeObstacle(13, Vec2(2.0, 0.0))};
  TimedDelaunayGraph g;
  g.Build(Robot(), Vec2(2.0, 0.0), obs, RobotParams());
  const int o10 = 5, o11 = 6, o12 = 7, o13 = 8;
  ASSERT_EQ(g.vertices().size(), 9u);
  EXPECT_EQ(g.NumTriangulationVertices(0), 9 - 3);
  EXPECT_EQ(g.Representative(o11, 0), o10);
  EXPECT_EQ(g.Representative(o12, 0), TimedDelaunayGraph::kRobotVertex);
  EXPECT_EQ(g.Representative(o13, 0), TimedDelaunayGraph::kTargetVertex);
  // Obstacle 12 moves off the robot: a vertex of its own later.
  EXPECT_EQ(g.Representative(o12, 5), o12);
  EXPECT_EQ(g.NumTriangulationVertices(5), 9 - 2);
  for (int k = 0; k < g.num_slices(); ++k) ExpectDelaunay(g, k);
  // The target stays recognised as a corner although its vertex also stands for an obstacle.
  std::vector<GraphEdge> edges;
  EXPECT_TRUE(g.Locate(0, Vec2(1.9, 0.05), -1, &edges).target_is_corner);
}

TEST(TimedDelaunayGraph, LocateAgreesWithBruteForceOnHundredsOfObstacles) {
  auto rng = MakeRng(42, 0, "graph_test");
  std::vector<Obstacle> obs;
  for (int i = 0; i < 400; ++i) {
    const double r = 3.4 * std::sqrt(UniformReal(rng, 0.0, 1.0));
    const double a = UniformReal(rng, -M_PI, M_PI);
    obs.push_back(MakeObstacle(i, Vec2(r * std::cos(a), r * std::sin(a)),
                               Vec2(UniformReal(rng, -1, 1), UniformReal(rng, -1, 1))));
  }
  TimedDelaunayGraph g;
  g.Build(Robot(), Vec2(2.0, 1.0), obs, RobotParams());
  EXPECT_EQ(g.num_obstacles_in_graph(), 400);
  for (int k : {0, 7, 15}) {
    ExpectDelaunay(g, k);
    int hint = -1;
    for (int q = 0; q < 200; ++q) {
      const Vec2 p(UniformReal(rng, -4.5, 4.5), UniformReal(rng, -4.5, 4.5));
      std::vector<GraphEdge> edges;
      const GraphLocation loc = g.Locate(k, p, hint, &edges);
      // The same answer without a hint.
      const GraphLocation plain = g.Locate(k, p, -1, nullptr);
      EXPECT_EQ(loc.kind, plain.kind);
      hint = loc.hint;
      ASSERT_GE(hint, 0);
      if (loc.kind == GraphLocateKind::kFace) {
        EXPECT_EQ(loc.corners, plain.corners);
        const Vec2 a = g.Position(loc.corners[0], k), b = g.Position(loc.corners[1], k),
                   c = g.Position(loc.corners[2], k);
        EXPECT_TRUE(InTriangle(p, a, b, c));
        EXPECT_EQ(edges.size(), 3u);
      } else {
        ASSERT_EQ(loc.kind, GraphLocateKind::kOutsideConvexHull);
        // No finite triangle contains p.
        for (const auto& t : g.Triangles(k)) {
          EXPECT_FALSE(
              InTriangle(p, g.Position(t[0], k), g.Position(t[1], k), g.Position(t[2], k), -1e-9));
        }
        EXPECT_GE(edges.size(), 1u);
        int infinite = 0;
        for (int c : loc.corners) infinite += c < 0;
        EXPECT_EQ(infinite, 1);
      }
    }
  }
}

TEST(TimedDelaunayGraph, LocateOnEdgeReportsBothTriangles) {
  // Square of frame points around the robot: the diagonal through the robot is an edge.
  TimedDelaunayGraphOptions opt;
  opt.frame_points = {Vec2(1, 1), Vec2(-1, 1), Vec2(-1, -1), Vec2(1, -1)};
  TimedDelaunayGraph g;
  g.Build(Robot(), Vec2(3.0, 0.0), {}, RobotParams(), opt);
  // Midpoint of the segment robot -> target: on the edge (0, 1) or strictly inside a face.
  std::vector<GraphEdge> edges;
  const GraphLocation loc = g.Locate(0, Vec2(1.5, 0.0), -1, &edges);
  if (loc.kind == GraphLocateKind::kEdge) {
    EXPECT_EQ(edges.size(), 5u);
  } else {
    EXPECT_EQ(loc.kind, GraphLocateKind::kFace);
  }
  EXPECT_TRUE(loc.target_is_corner);
  // A point on a hull edge away from vertices.
  edges.clear();
  const GraphLocation hull = g.Locate(0, Vec2(0.0, 1.0), -1, &edges);
  EXPECT_EQ(hull.kind, GraphLocateKind::kEdge);
  EXPECT_GE(edges.size(), 3u);
  // Far outside.
  edges.clear();
  EXPECT_EQ(g.Locate(0, Vec2(0.0, 50.0), -1, &edges).kind, GraphLocateKind::kOutsideConvexHull);
  EXPECT_GE(edges.size(), 1u);
  EXPECT_THROW(g.Locate(99, Vec2::Zero(), -1, nullptr), InputError);
}

}  // namespace
}  // namespace stwp
