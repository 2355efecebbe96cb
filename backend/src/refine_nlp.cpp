#include "stwp/backend/refine_nlp.hpp"

#include <algorithm>
#include <cmath>

namespace stwp::backend {

RefineNlp::RefineNlp(const TermList& terms, const StaticMap* map, const Eigen::Matrix2Xd& q0,
                     const ControlLayout& layout)
    : map_(map), layout_(layout), q0_(q0), scratch_q_(q0), scratch_g_(2, q0.cols()) {
  objective_terms_.smoothness = terms.smoothness;
  objective_terms_.fitness = terms.fitness;

  // Hessian structure: equal axes of free points at most three apart (lower triangle).
  const int m = layout_.num_free();
  hess_index_.assign(static_cast<size_t>(m) * 8, -1);
  for (int a = 0; a < m; ++a) {
    for (int b = std::max(0, a - 3); b <= a; ++b) {
      for (int axis = 0; axis < 2; ++axis) {
        hess_index_[(a * 4 + (a - b)) * 2 + axis] = static_cast<int>(hess_rows_.size());
        hess_rows_.push_back(2 * a + axis);
        hess_cols_.push_back(2 * b + axis);
      }
    }
  }
  hess_objective_.assign(hess_rows_.size(), 0.0);
  auto add_objective = [&](const auto& placed) {
    const auto comb = placed.term.Combination();
    const double w = placed.term.weight;
    const int np = static_cast<int>(placed.index.size());
    for (int k = 0; k < np; ++k) {
      for (int l = 0; l < np; ++l) {
        if (!layout_.IsFree(placed.index[k]) || !layout_.IsFree(placed.index[l])) continue;
        const int a = placed.index[k] - layout_.first_free;
        const int b = placed.index[l] - layout_.first_free;
        if (a < b) continue;
        for (int axis = 0; axis < 2; ++axis) {
          hess_objective_[HessIndex(a, b, axis)] += 2.0 * w * comb.coeff[k] * comb.coeff[l];
        }
      }
    }
  };
  for (const auto& t : objective_terms_.smoothness) add_objective(t);
  for (const auto& t : objective_terms_.fitness) add_objective(t);

  // Constraints, in a fixed order: pairs, ESDF, dynamic, velocity, acceleration.
  for (const auto& t : terms.static_collision) {
    Constraint c;
    c.kind = ConstraintKind::kPair;
    c.index[0] = t.index[0];
    c.p = t.term.pair.p;
    c.v = t.term.pair.v;
    c.lower = t.term.clearance;
    c.has_lower = true;
    constraints_.push_back(c);
  }
  for (const auto& t : terms.esdf_clearance) {
    Constraint c;
    c.kind = ConstraintKind::kEsdf;
    c.index[0] = t.index[0];
    c.robot_radius = t.term.robot_radius;
    c.lower = t.term.clearance;
    c.has_lower = true;
    constraints_.push_back(c);
  }
  for (const auto& t : terms.dynamic_clearance) {
    Constraint c;
    c.kind = ConstraintKind::kDynamic;
    c.num_points = 4;
    for (int k = 0; k < 4; ++k) {
      c.index[k] = t.index[k];
      c.coeff[k] = t.term.basis[k];
    }
    c.offset = t.term.obstacle;
    // Normalised by D^2 (as the limits below): Ipopt's tolerances are absolute, and a raw
    // bound of (a_max ts^2)^2 = 1e-4 for ts = 0.1 s would sit below them.
    c.scale = 1.0 / (t.term.safe_distance * t.term.safe_distance);
    c.lower = 1.0;
    c.has_lower = true;
    constraints_.push_back(c);
  }
  auto add_limit = [&](const auto& placed, ConstraintKind kind) {
    Constraint c;
    c.kind = kind;
    c.num_points = static_cast<int>(placed.index.size());
    for (int k = 0; k < c.num_points; ++k) {
      c.index[k] = placed.index[k];
      c.coeff[k] = placed.term.comb.coeff[k];
    }
    const double bound = placed.term.limit_distance * placed.term.limit_distance;
    c.scale = bound > 0.0 ? 1.0 / bound : 1.0;
    c.upper = bound > 0.0 ? 1.0 : 0.0;
    c.has_upper = true;
    constraints_.push_back(c);
  };
  for (const auto& t : terms.velocity) add_limit(t, ConstraintKind::kVelocity);
  for (const auto& t : terms.acceleration) add_limit(t, ConstraintKind::kAcceleration);

  jacobian_nonzeros_ = 0;
  for (Constraint& c : constraints_) {
    c.jac_offset = jacobian_nonzeros_;
    for (int k = 0; k < c.num_points; ++k) {
      if (layout_.IsFree(c.index[k])) jacobian_nonzeros_ += 2;
    }
  }
}

void RefineNlp::LoadFree(const double* x, Eigen::Matrix2Xd* q) const {
  std::copy(x, x + num_variables(), q->data() + 2 * layout_.first_free);
}

Eigen::Matrix2Xd RefineNlp::ControlPoints(const double* x) const {
  Eigen::Matrix2Xd q = q0_;
  LoadFree(x, &q);
  return q;
}

Vec2 RefineNlp::Combination(const Constraint& c, const Eigen::Matrix2Xd& q) const {
  Vec2 s = -c.offset;
  for (int k = 0; k < c.num_points; ++k) s += c.coeff[k] * Vec2(q.col(c.index[k]));
  return s;
}

void RefineNlp::Bounds(double inf, double* x_l, double* x_u, double* g_l, double* g_u) const {
  for (int i = 0; i < num_variables(); ++i) {
    x_l[i] = -inf;
    x_u[i] = inf;
  }
  for (int i = 0; i < num_constraints(); ++i) {
    const Constraint& c = constraints_[i];
    g_l[i] = c.has_lower ? c.lower : -inf;
    g_u[i] = c.has_upper ? c.upper : inf;
  }
}

void RefineNlp::StartingPoint(double* x) const {
  std::copy(q0_.data() + 2 * layout_.first_free,
            q0_.data() + 2 * layout_.first_free + num_variables(), x);
}

bool RefineNlp::Objective(const double* x, double* f) const {
  LoadFree(x, &scratch_q_);
  return EvaluateObjective(objective_terms_, scratch_q_, f, nullptr);
}

bool RefineNlp::Gradient(const double* x, double* grad) const {
  LoadFree(x, &scratch_q_);
  double f = 0.0;
  if (!EvaluateObjective(objective_terms_, scratch_q_, &f, &scratch_g_)) return false;
  const double* g = scratch_g_.data() + 2 * layout_.first_free;
  std::copy(g, g + num_variables(), grad);
  return true;
}

bool RefineNlp::Constraints(const double* x, double* g) const {
  LoadFree(x, &scratch_q_);
  for (int i = 0; i < num_constraints(); ++i) {
    const Constraint& c = constraints_[i];
    const Vec2 q = scratch_q_.col(c.index[0]);
    switch (c.kind) {
      case ConstraintKind::kPair:
        g[i] = (q - c.p).dot(c.v);
        break;
      case ConstraintKind::kEsdf:
        g[i] = map_->esdf.Distance(q) - c.robot_radius;
        break;
      case ConstraintKind::kDynamic:
      case ConstraintKind::kVelocity:
      case ConstraintKind::kAcceleration:
        g[i] = c.scale * Combination(c, scratch_q_).squaredNorm();
        break;
    }
    if (!std::isfinite(g[i])) return false;
  }
  return true;
}

void RefineNlp::JacobianStructure(int* rows, int* cols) const {
  for (int i = 0; i < num_constraints(); ++i) {
    const Constraint& c = constraints_[i];
    int e = c.jac_offset;
    for (int k = 0; k < c.num_points; ++k) {
      if (!layout_.IsFree(c.index[k])) continue;
      const int var = 2 * (c.index[k] - layout_.first_free);
      rows[e] = i, cols[e] = var, ++e;
      rows[e] = i, cols[e] = var + 1, ++e;
    }
  }
}

bool RefineNlp::JacobianValues(const double* x, double* values) const {
  LoadFree(x, &scratch_q_);
  for (int i = 0; i < num_constraints(); ++i) {
    const Constraint& c = constraints_[i];
    int e = c.jac_offset;
    if (c.kind == ConstraintKind::kPair || c.kind == ConstraintKind::kEsdf) {
      if (!layout_.IsFree(c.index[0])) continue;
      Vec2 grad = c.v;
      if (c.kind == ConstraintKind::kEsdf) {
        map_->esdf.DistanceWithGradient(scratch_q_.col(c.index[0]), &grad);
        if (!grad.allFinite()) return false;
      }
      values[e] = grad.x();
      values[e + 1] = grad.y();
      continue;
    }
    const Vec2 s = Combination(c, scratch_q_);
    for (int k = 0; k < c.num_points; ++k) {
      if (!layout_.IsFree(c.index[k])) continue;
      values[e++] = 2.0 * c.scale * c.coeff[k] * s.x();
      values[e++] = 2.0 * c.scale * c.coeff[k] * s.y();
    }
  }
  return true;
}

void RefineNlp::HessianStructure(int* rows, int* cols) const {
  std::copy(hess_rows_.begin(), hess_rows_.end(), rows);
  std::copy(hess_cols_.begin(), hess_cols_.end(), cols);
}

bool RefineNlp::HessianValues(const double* x, double obj_factor, const double* lambda,
                              double* values) const {
  (void)x;  // every Hessian block is constant
  for (size_t e = 0; e < hess_objective_.size(); ++e) values[e] = obj_factor * hess_objective_[e];
  for (int i = 0; i < num_constraints(); ++i) {
    const Constraint& c = constraints_[i];
    if (c.kind == ConstraintKind::kPair || c.kind == ConstraintKind::kEsdf) continue;
    for (int k = 0; k < c.num_points; ++k) {
      for (int l = 0; l < c.num_points; ++l) {
        if (!layout_.IsFree(c.index[k]) || !layout_.IsFree(c.index[l])) continue;
        const int a = c.index[k] - layout_.first_free;
        const int b = c.index[l] - layout_.first_free;
        if (a < b) continue;
        const double h = 2.0 * c.scale * c.coeff[k] * c.coeff[l] * lambda[i];
        values[HessIndex(a, b, 0)] += h;
        values[HessIndex(a, b, 1)] += h;
      }
    }
  }
  return true;
}

}  // namespace stwp::backend
