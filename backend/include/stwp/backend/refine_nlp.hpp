#pragma once
// The Ipopt formulation of one refinement subproblem as plain arrays (no Ipopt types), so
// the derivatives can be tested directly: variables are the free control points
// (x_{2k}, x_{2k+1}) = Q_{first_free + k}; the objective is the smoothness + fitness part of
// the shared TermList; the constraints come from its other terms (docs/backend.md#ipoptrefiner):
//   pairs      (Q_j - p) . v >= s_f                         (linear)
//   ESDF       esdf(Q_j) - r_robot >= s_f                   (kEsdf model; Hessian taken as 0,
//                                                            so Ipopt runs it quasi-Newton)
//   dynamic    |B(t_m) - o_i(t_m)|^2 >= D^2                 (B(t_m): four control points)
//   velocity   |Q_{i+1} - Q_i|^2 <= (v_max ts)^2
//   accel.     |Q_{i+2} - 2 Q_{i+1} + Q_i|^2 <= (a_max ts^2)^2
// The squared-norm constraints are divided by their bound (D^2, limit^2), so they read
// "<= 1" / ">= 1": Ipopt's tolerances are absolute. The Hessian of the Lagrangian is exact (the
// objective is quadratic, the squared-norm constraints have constant Hessians); its lower triangle
// couples only equal axes of control points at most three apart.
#include <Eigen/Core>
#include <array>
#include <vector>

#include "stwp/backend/refine_terms.hpp"

namespace stwp::backend {

class RefineNlp {
 public:
  enum class ConstraintKind { kPair, kEsdf, kDynamic, kVelocity, kAcceleration };

  /// `terms` (built with only_free_windows) and `map` must outlive the object; q0 (2 x n)
  /// gives the fixed control points and the starting point.
  RefineNlp(const TermList& terms, const StaticMap* map, const Eigen::Matrix2Xd& q0,
            const ControlLayout& layout);

  int num_variables() const { return 2 * layout_.num_free(); }
  int num_constraints() const { return static_cast<int>(constraints_.size()); }
  int jacobian_nonzeros() const { return jacobian_nonzeros_; }
  int hessian_nonzeros() const { return static_cast<int>(hess_rows_.size()); }
  ConstraintKind kind(int i) const { return constraints_[i].kind; }

  /// Variable bounds (none: +-infinity as `inf`) and constraint bounds.
  void Bounds(double inf, double* x_l, double* x_u, double* g_l, double* g_u) const;
  void StartingPoint(double* x) const;
  bool Objective(const double* x, double* f) const;
  bool Gradient(const double* x, double* grad) const;
  bool Constraints(const double* x, double* g) const;
  void JacobianStructure(int* rows, int* cols) const;
  bool JacobianValues(const double* x, double* values) const;
  void HessianStructure(int* rows, int* cols) const;
  /// obj_factor * Hess(f) + sum_i lambda_i Hess(g_i), lower triangle.
  bool HessianValues(const double* x, double obj_factor, const double* lambda,
                     double* values) const;
  /// The full 2 x n control points for variables x.
  Eigen::Matrix2Xd ControlPoints(const double* x) const;

 private:
  struct Constraint {
    ConstraintKind kind = ConstraintKind::kPair;
    int num_points = 1;                        ///< consecutive control points read
    std::array<int, 4> index{};                ///< their indices
    std::array<double, 4> coeff{};             ///< combination (squared-norm kinds)
    Vec2 offset = Vec2::Zero();                ///< subtracted (the obstacle for kDynamic)
    Vec2 p = Vec2::Zero(), v = Vec2::UnitX();  ///< kPair
    double robot_radius = 0.0;                 ///< kEsdf
    double scale = 1.0;                        ///< squared-norm kinds: g = scale |combination|^2
    double lower = 0.0, upper = 0.0;
    bool has_upper = false, has_lower = false;
    int jac_offset = 0;  ///< first Jacobian entry
  };
  // Index of the Hessian entry (row var 2a + axis, col var 2b + axis), a >= b >= a - 3.
  int HessIndex(int a, int b, int axis) const { return hess_index_[(a * 4 + (a - b)) * 2 + axis]; }
  Vec2 Combination(const Constraint& c, const Eigen::Matrix2Xd& q) const;
  void LoadFree(const double* x, Eigen::Matrix2Xd* q) const;

  const StaticMap* map_;
  ControlLayout layout_;
  Eigen::Matrix2Xd q0_;
  TermList objective_terms_;  // smoothness + fitness only
  std::vector<Constraint> constraints_;
  int jacobian_nonzeros_ = 0;
  std::vector<int> hess_index_;
  std::vector<int> hess_rows_, hess_cols_;
  std::vector<double> hess_objective_;  // constant Hessian of the objective, per entry
  mutable Eigen::Matrix2Xd scratch_q_, scratch_g_;
};

}  // namespace stwp::backend
