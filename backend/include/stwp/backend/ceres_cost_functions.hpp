#pragma once
// The back-end's cost terms as Ceres residual blocks (docs/backend.md#the-problem): one term as
// the shared TermCostFunction (stwp/bspline_ceres/term_cost_function.hpp; N parameter blocks of
// size 2, analytic Jacobians from Term::Evaluate), or many stacked into one GroupCostFunction.
// Public so tests can hand them to ceres::GradientChecker.
#include <ceres/cost_function.h>
#include <ceres/problem.h>

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <vector>

#include "stwp/backend/refine_terms.hpp"
#include "stwp/core/enum_names.hpp"
#include "stwp/bspline_ceres/term_cost_function.hpp"

namespace stwp::backend {

/// Consecutive control points [first, first + size) held as one Ceres parameter block of
/// 2 * size coordinates.
struct PointGroup {
  int first = 0;
  int size = 1;
};

/// Splits n control points into parameter blocks: the fixed points before `first_free` as
/// one block, the free points [first_free, last_free] in near-equal groups of at most
/// `group_points`, the fixed points after last_free as one block. Empty parts are left out.
std::vector<PointGroup> MakePointGroups(int n, int first_free, int last_free, int group_points);

/// Every term whose first control point lies in one group, stacked into one residual block
/// over the consecutive groups those terms read. With groups of three points a whole
/// problem is about ten such blocks instead of forty (one per window and pair), which is
/// what Ceres' per-block work (evaluation, J^T J, bookkeeping) scales with, at the price of
/// a few structural zeros in each block's Jacobian.
class GroupCostFunction final : public ceres::CostFunction {
 public:
  /// `groups`: the consecutive groups the block reads, in order.
  explicit GroupCostFunction(std::vector<PointGroup> groups);
  /// Adds a term whose points all lie within the groups.
  template <class Term>
  void Add(const PlacedTerm<Term>& placed) {
    static_assert(Term::kNumPoints <= kMaxTermPoints && Term::kNumResiduals <= kMaxTermResiduals,
                  "term too large for GroupCostFunction");
    Entry e;
    e.row = num_residuals();
    e.num_points = Term::kNumPoints;
    e.num_residuals = Term::kNumResiduals;
    for (int k = 0; k < Term::kNumPoints; ++k) {
      const int point = placed.index[k];
      e.offset[k] = 2 * (point - first_point_);
      e.block[k] = BlockOf(point);
      e.column[k] = 2 * (point - groups_[e.block[k]].first);
    }
    e.term = &placed.term;
    e.eval = [](const void* term, double const* const* q, double* r, double** j) {
      return static_cast<const Term*>(term)->Evaluate(q, r, j);
    };
    entries_.push_back(e);
    set_num_residuals(num_residuals() + Term::kNumResiduals);
  }
  bool empty() const { return entries_.empty(); }
  const std::vector<PointGroup>& groups() const { return groups_; }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override;

 private:
  static constexpr int kMaxTermPoints = 4;
  static constexpr int kMaxTermResiduals = 2;
  static constexpr int kMaxPoints = 32;  // points the groups of one block may hold
  struct Entry {
    int row = 0;
    int num_points = 0;
    int num_residuals = 0;
    std::array<int, kMaxTermPoints> offset{};  // coordinate offset in the gathered points
    std::array<int, kMaxTermPoints> block{};   // parameter block of each point
    std::array<int, kMaxTermPoints> column{};  // column of the point within that block
    const void* term = nullptr;                // points into the TermList (outlives the solve)
    bool (*eval)(const void*, double const* const*, double*, double**) = nullptr;
  };
  int BlockOf(int point) const;

  std::vector<PointGroup> groups_;
  int first_point_ = 0;
  int num_points_ = 0;
  std::vector<Entry> entries_;
};

/// How the terms become Ceres residual and parameter blocks (CeresRefiner).
enum class CeresBlockLayout {
  /// One parameter block per control point, one residual block per term (TermCostFunction).
  kPerTerm,
  /// One parameter block per control point; the jerk, velocity, acceleration, fitness and
  /// dynamic terms of each window of four points stacked into one block
  /// (a GroupCostFunction over four one-point groups), collision terms one block each.
  kPerWindow,
  /// Parameter blocks of `group_points` consecutive free control points (MakePointGroups),
  /// every term starting in a group stacked into one block (GroupCostFunction). Fewest
  /// blocks, and fastest on these banded problems (docs/backend.md).
  kPerGroup,
};
/// The names of CeresBlockLayout's values: ToString and FromName read only this table.
inline constexpr EnumName<CeresBlockLayout> kCeresBlockLayoutNames[] = {
    {CeresBlockLayout::kPerTerm, "term"},
    {CeresBlockLayout::kPerWindow, "window"},
    {CeresBlockLayout::kPerGroup, "group"},
};
inline const char* ToString(CeresBlockLayout value) {
  return NameOf(kCeresBlockLayoutNames, value);
}
/// "term" | "window" | "group"; false otherwise.
bool CeresBlockLayoutFromString(const std::string& name, CeresBlockLayout* layout);

/// Adds every term of `terms` to `problem` as residual blocks over parameter blocks that
/// point into q (2 x n), in the given layout; the parameter blocks holding fixed control
/// points (outside `layout`'s free range) are set constant. The objective, sum of
/// 1/2 |r|^2, is the same function of q in every layout.
void AddTermBlocks(const TermList& terms, const ControlLayout& layout, CeresBlockLayout block_layout,
                   int group_points, Eigen::Matrix2Xd* q, ceres::Problem* problem);
}  // namespace stwp::backend
