// Timed Delaunay triangle graph. The only translation unit of stwp that includes CGAL.
#include "stwp/frontend/timed_delaunay_graph.hpp"

#include <CGAL/Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "stwp/core/validation.hpp"

namespace stwp {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
using CgalPoint = Kernel::Point_2;

/// Vertex info: the role of the first input point inserted at this position and its input
/// index; later coincident inputs share the vertex and are recorded in Slice::handle_of_input.
struct VertexInfo {
  GraphVertexRole role = GraphVertexRole::kFramePoint;
  int input = -1;        ///< -1 for CGAL's infinite vertex
  int obstacle_id = -1;  ///< Obstacle::id for obstacles, -1 for the others
};

using Vb = CGAL::Triangulation_vertex_base_with_info_2<VertexInfo, Kernel>;
using Fb = CGAL::Triangulation_face_base_2<Kernel>;
using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
using Delaunay = CGAL::Delaunay_triangulation_2<Kernel, Tds>;
using VertexHandle = Delaunay::Vertex_handle;
using FaceHandle = Delaunay::Face_handle;

CgalPoint ToCgal(const Vec2& p) { return CgalPoint(p.x(), p.y()); }

void Require(bool ok, const std::string& field, double value, const std::string& reason) {
  if (!ok) throw InputError("<input>", field, FormatNumber(value), reason);
}

}  // namespace

struct TimedDelaunayGraph::Impl {
  struct Slice {
    Delaunay dt;
    std::vector<VertexHandle> handle_of_input;
  };
  std::vector<GraphVertex> vertices;
  std::vector<Slice> slices;
  double slice_dt = 0.2;
  Vec2 target = Vec2::Zero();
  bool target_clipped = false;
  int num_obstacles = 0;

  const Slice& At(int k) const {
    if (k < 0 || k >= static_cast<int>(slices.size())) {
      throw InputError("<input>", "slice", std::to_string(k),
                       "outside [0, " + std::to_string(slices.size()) + ")");
    }
    return slices[static_cast<std::size_t>(k)];
  }
  Vec2 Position(int vertex, int k) const {
    const GraphVertex& v = vertices[static_cast<std::size_t>(vertex)];
    return v.disc.PositionAt(k * slice_dt);
  }
};

// ---------------------------------------------------------------------------------------
// Options and names
// ---------------------------------------------------------------------------------------

bool TimedDelaunayGraphOptions::IsValid(std::string* error) const {
  const PrefixedFail fail(error, "TimedDelaunayGraphOptions::");
  if (!std::isfinite(horizon) || horizon <= 0.0) return fail("horizon", horizon, "> 0");
  if (!std::isfinite(slice_dt) || slice_dt <= 0.0) return fail("slice_dt", slice_dt, "> 0");
  if (slice_dt > horizon) return fail("slice_dt", slice_dt, "<= horizon");
  if (horizon / slice_dt > 10000.0) {
    return fail("slice_dt", slice_dt, ">= horizon / 10000 (at most 10000 slices)");
  }
  if (!std::isfinite(range_slack) || range_slack < 0.0) {
    return fail("range_slack", range_slack, ">= 0");
  }
  for (std::size_t i = 0; i < frame_points.size(); ++i) {
    if (!frame_points[i].allFinite()) {
      return fail("frame_points[" + std::to_string(i) + "]",
                  frame_points[i].allFinite() ? 0.0 : std::nan(""), "finite");
    }
  }
  return true;
}

// ---------------------------------------------------------------------------------------
// Construction
// ---------------------------------------------------------------------------------------

TimedDelaunayGraph::TimedDelaunayGraph() : impl_(std::make_unique<Impl>()) {}
TimedDelaunayGraph::~TimedDelaunayGraph() = default;
TimedDelaunayGraph::TimedDelaunayGraph(TimedDelaunayGraph&&) noexcept = default;
TimedDelaunayGraph& TimedDelaunayGraph::operator=(TimedDelaunayGraph&&) noexcept = default;

void TimedDelaunayGraph::Build(const RobotState& robot, const Vec2& target,
                               const std::vector<Obstacle>& obstacles, const RobotParams& params,
                               const TimedDelaunayGraphOptions& options) {
  ValidateOrThrow(options, "<options>", "graph");
  ValidateOrThrow(params, "<options>", "robot");
  Require(robot.position.allFinite(), "robot.position", robot.position.sum(), "not finite");
  Require(std::isfinite(robot.yaw), "robot.yaw", robot.yaw, "not finite");
  Require(target.allFinite(), "target", target.sum(), "not finite");
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const Obstacle& o = obstacles[i];
    const std::string name = "obstacles[" + std::to_string(i) + "]";
    Require(o.position.allFinite(), name + ".position", o.position.sum(), "not finite");
    Require(o.velocity.allFinite(), name + ".velocity", o.velocity.sum(), "not finite");
    Require(std::isfinite(o.radius) && o.radius >= 0.0, name + ".radius", o.radius,
            "finite and >= 0");
  }

  auto impl = std::make_unique<Impl>();
  impl->slice_dt = options.slice_dt;
  const int last_slice =
      std::max(1, static_cast<int>(std::ceil(options.horizon / options.slice_dt - 1e-9)));

  // Clip the target to the sensing window (a disc around the robot).
  const Vec2 offset = target - robot.position;
  const double range = params.sensing_range;
  impl->target = target;
  if (offset.norm() > range) {
    impl->target = robot.position + offset * (range / offset.norm());
    impl->target_clipped = true;
  }

  auto& verts = impl->vertices;
  GraphVertex v;
  v.disc.radius = 0.0;
  v.role = GraphVertexRole::kRobot;
  v.disc.position = robot.position;
  verts.push_back(v);
  v.role = GraphVertexRole::kTarget;
  v.disc.position = impl->target;
  verts.push_back(v);
  const double c = std::cos(robot.yaw), s = std::sin(robot.yaw);
  for (const Vec2& f : options.frame_points) {
    v.role = GraphVertexRole::kFramePoint;
    v.disc.position = robot.position + Vec2(c * f.x() - s * f.y(), s * f.x() + c * f.y());
    verts.push_back(v);
  }
  const double keep = range + options.range_slack;
  for (std::size_t i = 0; i < obstacles.size(); ++i) {
    const Obstacle& o = obstacles[i];
    if ((o.position - robot.position).norm() > keep) continue;
    v.role = GraphVertexRole::kObstacle;
    v.obstacle_index = static_cast<int>(i);
    v.disc = o;
    verts.push_back(v);
    ++impl->num_obstacles;
  }

  impl->slices.resize(static_cast<std::size_t>(last_slice) + 1);
  for (int k = 0; k <= last_slice; ++k) {
    Impl::Slice& slice = impl->slices[static_cast<std::size_t>(k)];
    slice.handle_of_input.resize(verts.size());
    // Insert one by one, walking from the previous vertex: CGAL returns the existing vertex
    // for a duplicate point, so every input keeps a handle even when points coincide.
    FaceHandle hint;
    for (std::size_t i = 0; i < verts.size(); ++i) {
      const VertexHandle h = slice.dt.insert(ToCgal(impl->Position(static_cast<int>(i), k)), hint);
      if (h->info().input < 0) {
        h->info().input = static_cast<int>(i);
        h->info().role = verts[i].role;
        h->info().obstacle_id = verts[i].disc.id;
      }
      slice.handle_of_input[i] = h;
      hint = h->face();
    }
  }
  impl_ = std::move(impl);
}

// ---------------------------------------------------------------------------------------
// Queries
// ---------------------------------------------------------------------------------------

bool TimedDelaunayGraph::built() const { return impl_ && !impl_->slices.empty(); }
int TimedDelaunayGraph::num_slices() const { return static_cast<int>(impl_->slices.size()); }
double TimedDelaunayGraph::slice_dt() const { return impl_->slice_dt; }
double TimedDelaunayGraph::slice_time(int k) const { return k * impl_->slice_dt; }

int TimedDelaunayGraph::SliceAt(double t) const {
  const int last = num_slices() - 1;
  if (last < 0) return 0;
  if (!(t > 0.0)) return 0;  // also NaN
  const double k = std::floor(t / impl_->slice_dt + 0.5);
  return k >= last ? last : static_cast<int>(k);
}

const std::vector<GraphVertex>& TimedDelaunayGraph::vertices() const { return impl_->vertices; }
const Vec2& TimedDelaunayGraph::target() const { return impl_->target; }
bool TimedDelaunayGraph::target_clipped() const { return impl_->target_clipped; }
int TimedDelaunayGraph::num_obstacles_in_graph() const { return impl_->num_obstacles; }

Vec2 TimedDelaunayGraph::Position(int vertex, int slice) const {
  impl_->At(slice);
  if (vertex < 0 || vertex >= static_cast<int>(impl_->vertices.size())) {
    throw InputError("<input>", "vertex", std::to_string(vertex), "no such input index");
  }
  return impl_->Position(vertex, slice);
}

int TimedDelaunayGraph::Representative(int vertex, int slice) const {
  const Impl::Slice& s = impl_->At(slice);
  if (vertex < 0 || vertex >= static_cast<int>(s.handle_of_input.size())) {
    throw InputError("<input>", "vertex", std::to_string(vertex), "no such input index");
  }
  return s.handle_of_input[static_cast<std::size_t>(vertex)]->info().input;
}

int TimedDelaunayGraph::NumTriangulationVertices(int slice) const {
  return static_cast<int>(impl_->At(slice).dt.number_of_vertices());
}

int TimedDelaunayGraph::NumFiniteFaces(int slice) const {
  const Delaunay& dt = impl_->At(slice).dt;
  return dt.dimension() == 2 ? static_cast<int>(dt.number_of_faces()) : 0;
}

int TimedDelaunayGraph::Dimension(int slice) const { return impl_->At(slice).dt.dimension(); }

std::vector<std::array<int, 3>> TimedDelaunayGraph::Triangles(int slice) const {
  const Delaunay& dt = impl_->At(slice).dt;
  std::vector<std::array<int, 3>> out;
  if (dt.dimension() < 2) return out;
  for (auto f = dt.finite_faces_begin(); f != dt.finite_faces_end(); ++f) {
    out.push_back(
        {f->vertex(0)->info().input, f->vertex(1)->info().input, f->vertex(2)->info().input});
  }
  return out;
}

GraphLocation TimedDelaunayGraph::Locate(int slice, const Vec2& p, int hint_vertex,
                                         std::vector<GraphEdge>* edges) const {
  const Impl::Slice& s = impl_->At(slice);
  const Delaunay& dt = s.dt;
  GraphLocation out;
  const int target_input = kTargetVertex;
  const VertexHandle target_handle = s.handle_of_input[static_cast<std::size_t>(target_input)];

  // Appends the edge (f, i) when both ends are finite.
  auto add_edge = [&](const FaceHandle& f, int i) {
    const VertexHandle a = f->vertex(Delaunay::ccw(i));
    const VertexHandle b = f->vertex(Delaunay::cw(i));
    if (dt.is_infinite(a) || dt.is_infinite(b) || edges == nullptr) return;
    GraphEdge e;
    e.a = a->info().input;
    e.b = b->info().input;
    e.pa = Vec2(a->point().x(), a->point().y());
    e.pb = Vec2(b->point().x(), b->point().y());
    edges->push_back(e);
  };
  auto has_target = [&](const FaceHandle& f) { return f->has_vertex(target_handle); };

  if (!p.allFinite() || dt.dimension() < 2) {
    out.kind = GraphLocateKind::kOutsideAffineHull;
    if (dt.dimension() == 1) {
      for (auto e = dt.finite_edges_begin(); e != dt.finite_edges_end(); ++e) {
        add_edge(e->first, e->second);
      }
    }
    out.hint = hint_vertex;
    return out;
  }

  FaceHandle start;
  if (hint_vertex >= 0 && hint_vertex < static_cast<int>(s.handle_of_input.size())) {
    start = s.handle_of_input[static_cast<std::size_t>(hint_vertex)]->face();
  }
  Delaunay::Locate_type lt;
  int li = 0;
  const FaceHandle f = dt.locate(ToCgal(p), lt, li, start);

  for (int i = 0; i < 3; ++i) {
    out.corners[static_cast<std::size_t>(i)] =
        dt.is_infinite(f->vertex(i)) ? -1 : f->vertex(i)->info().input;
  }
  for (int i = 0; i < 3; ++i) {
    if (!dt.is_infinite(f->vertex(i))) {
      out.hint = f->vertex(i)->info().input;
      break;
    }
  }

  switch (lt) {
    case Delaunay::FACE: {
      out.kind = GraphLocateKind::kFace;
      for (int i = 0; i < 3; ++i) add_edge(f, i);
      out.target_is_corner = has_target(f);
      break;
    }
    case Delaunay::EDGE: {
      out.kind = GraphLocateKind::kEdge;
      const FaceHandle g = f->neighbor(li);
      for (int i = 0; i < 3; ++i) add_edge(f, i);
      const int gi = g->index(f);
      for (int i = 0; i < 3; ++i) {
        if (i != gi) add_edge(g, i);
      }
      out.target_is_corner = has_target(f) || has_target(g);
      break;
    }
    case Delaunay::VERTEX: {
      out.kind = GraphLocateKind::kVertex;
      const VertexHandle v = f->vertex(li);
      out.hint = v->info().input;
      out.target_is_corner = (v == target_handle);
      auto fc = dt.incident_faces(v), done = fc;
      do {
        if (!dt.is_infinite(fc)) {
          add_edge(fc, fc->index(v));
          out.target_is_corner = out.target_is_corner || has_target(fc);
        }
      } while (++fc != done);
      break;
    }
    case Delaunay::OUTSIDE_CONVEX_HULL: {
      out.kind = GraphLocateKind::kOutsideConvexHull;
      // The hull edge facing p, then the triangle behind it.
      const int inf = f->index(dt.infinite_vertex());
      add_edge(f, inf);
      const FaceHandle g = f->neighbor(inf);
      const int gi = g->index(f);
      for (int i = 0; i < 3; ++i) {
        if (i != gi) add_edge(g, i);
      }
      out.target_is_corner = has_target(g);
      break;
    }
    case Delaunay::OUTSIDE_AFFINE_HULL:
      out.kind = GraphLocateKind::kOutsideAffineHull;
      break;
  }
  return out;
}

}  // namespace stwp
