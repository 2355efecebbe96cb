#pragma once
// Timed Delaunay triangle graph G[t0 .. t0 + T_h] (docs/frontend.md#timed-delaunay-graph, paper
// "Delaunay Triangulation").
//
// One 2-D Delaunay triangulation per time slice k = 0..K (slice time k * slice_dt, K =
// horizon / slice_dt). Its vertices are the observed obstacles within sensing range at their
// predicted positions p_i + v_i * k * slice_dt, the mid target (clipped to the sensing
// window), the robot start and a few frame points around the robot. The triangulations are
// CGAL Delaunay_triangulation_2 objects hidden behind a pointer so that no CGAL header leaks
// into users of this class.
//
// Vertices are named by their "input index": 0 = robot start, 1 = target, 2 .. 2+F-1 = frame
// points, then the obstacles in range in query order. Points that coincide in a slice share
// one triangulation vertex; Representative() says which input index stands for the group.
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "stwp/core/enum_names.hpp"
#include "stwp/core/navigation.hpp"
#include "stwp/core/obstacle.hpp"
#include "stwp/core/robot.hpp"
#include "stwp/core/types.hpp"

namespace stwp {

struct TimedDelaunayGraphOptions {
  double horizon = 3.0;   ///< planning horizon T_h [s], > 0
  double slice_dt = 0.2;  ///< slice step [s], > 0 and <= horizon
  /// Frame points in the robot frame (x ahead, y left) [m] at t = 0, fixed in the world
  /// afterwards. They make the triangulation cover the free space around the robot even with
  /// no obstacle in view (docs/frontend.md#timed-delaunay-graph: 1 m ahead, two 3.5 m to the sides
  /// and 1 m behind).
  std::vector<Vec2> frame_points = {Vec2(1.0, 0.0), Vec2(-1.0, 3.5), Vec2(-1.0, -3.5)};
  /// Obstacles farther than RobotParams::sensing_range + this from the robot at t = 0 are
  /// left out of the graph [m], >= 0.
  double range_slack = 0.0;

  bool IsValid(std::string* error) const;
};

enum class GraphVertexRole { kRobot, kTarget, kFramePoint, kObstacle };
/// The names of GraphVertexRole's values: ToString and FromName read only this table.
inline constexpr EnumName<GraphVertexRole> kGraphVertexRoleNames[] = {
    {GraphVertexRole::kRobot, "robot"},
    {GraphVertexRole::kTarget, "target"},
    {GraphVertexRole::kFramePoint, "frame_point"},
    {GraphVertexRole::kObstacle, "obstacle"},
};
inline const char* ToString(GraphVertexRole value) { return NameOf(kGraphVertexRoleNames, value); }

/// An input point of every slice: a disc moving at constant velocity, with its role.
struct GraphVertex {
  GraphVertexRole role = GraphVertexRole::kFramePoint;
  int obstacle_index = -1;  ///< index into the query's obstacles (kObstacle only)
  /// kObstacle: a copy of the query's obstacle (position at t = 0, velocity, radius, id).
  /// The others: position at t = 0, velocity zero, radius 0, id -1.
  Obstacle disc;
};

/// A finite edge of a slice triangulation, by the input indices of its end vertices.
struct GraphEdge {
  int a = -1, b = -1;
  Vec2 pa = Vec2::Zero(), pb = Vec2::Zero();  ///< positions in the slice
};

/// Where a point lies in one slice (mirrors CGAL's Locate_type).
enum class GraphLocateKind {
  kFace,               ///< strictly inside a finite triangle
  kEdge,               ///< on an edge (both incident triangles are reported)
  kVertex,             ///< on a vertex (all incident triangles are reported)
  kOutsideConvexHull,  ///< in an infinite face: beyond a hull edge
  kOutsideAffineHull,  ///< the slice has fewer than three non-collinear vertices
};
/// The names of GraphLocateKind's values: ToString and FromName read only this table.
inline constexpr EnumName<GraphLocateKind> kGraphLocateKindNames[] = {
    {GraphLocateKind::kFace, "face"},
    {GraphLocateKind::kEdge, "edge"},
    {GraphLocateKind::kVertex, "vertex"},
    {GraphLocateKind::kOutsideConvexHull, "outside_convex_hull"},
    {GraphLocateKind::kOutsideAffineHull, "outside_affine_hull"},
};
inline const char* ToString(GraphLocateKind value) { return NameOf(kGraphLocateKindNames, value); }

struct GraphLocation {
  GraphLocateKind kind = GraphLocateKind::kOutsideAffineHull;
  /// Corners of the containing face (input indices, -1 = CGAL's infinite vertex); for
  /// kOutsideAffineHull all -1.
  std::array<int, 3> corners = {-1, -1, -1};
  /// True when the target vertex is a corner of one of the reported triangles.
  bool target_is_corner = false;
  /// A vertex near the point, to pass as the hint of the next Locate() (any slice).
  int hint = -1;
};

class TimedDelaunayGraph {
 public:
  TimedDelaunayGraph();
  ~TimedDelaunayGraph();
  TimedDelaunayGraph(TimedDelaunayGraph&&) noexcept;
  TimedDelaunayGraph& operator=(TimedDelaunayGraph&&) noexcept;
  TimedDelaunayGraph(const TimedDelaunayGraph&) = delete;
  TimedDelaunayGraph& operator=(const TimedDelaunayGraph&) = delete;

  /// Builds every slice. Throws InputError for invalid options or non-finite input (robot,
  /// target, obstacle position/velocity/radius).
  void Build(const RobotState& robot, const Vec2& target, const std::vector<Obstacle>& obstacles,
             const RobotParams& params,
             const TimedDelaunayGraphOptions& options = TimedDelaunayGraphOptions());

  bool built() const;
  int num_slices() const;  ///< K + 1 (t0 and K later slices)
  double slice_dt() const;
  double slice_time(int k) const;  ///< k * slice_dt
  /// The slice nearest to time t (clamped to [0, K]; times beyond the horizon use slice K).
  int SliceAt(double t) const;

  const std::vector<GraphVertex>& vertices() const;  ///< by input index
  static constexpr int kRobotVertex = 0;
  static constexpr int kTargetVertex = 1;
  const Vec2& target() const;   ///< clipped target
  bool target_clipped() const;  ///< true when the target lay outside the window
  int num_obstacles_in_graph() const;
  /// Position of a vertex in slice k.
  Vec2 Position(int vertex, int slice) const;
  /// Input index standing for the triangulation vertex that `vertex` was merged into.
  int Representative(int vertex, int slice) const;
  /// Number of distinct triangulation vertices / finite faces, and the dimension (-1..2).
  int NumTriangulationVertices(int slice) const;
  int NumFiniteFaces(int slice) const;
  int Dimension(int slice) const;
  /// Finite triangles of slice k as input-index triples (for tests and pictures).
  std::vector<std::array<int, 3>> Triangles(int slice) const;

  /// Locates p in slice k (CGAL locate, walking from `hint_vertex` when >= 0) and appends to
  /// *edges the finite edges of the triangles around p: the three edges of a finite face,
  /// the two triangles' four outer edges and the shared edge on an edge, the link of a
  /// vertex, the hull edge of an infinite face; every finite edge when the slice is
  /// degenerate (dimension < 2). `edges` may be null.
  GraphLocation Locate(int slice, const Vec2& p, int hint_vertex,
                       std::vector<GraphEdge>* edges) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace stwp
