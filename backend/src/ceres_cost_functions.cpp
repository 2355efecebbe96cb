#include "stwp/backend/ceres_cost_functions.hpp"

#include <ceres/problem.h>

#include <algorithm>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>

#include "validation.hpp"

namespace stwp::backend {

std::vector<PointGroup> MakePointGroups(int n, int first_free, int last_free, int group_points) {
  if (group_points < 1) {
    throw InputError("<options>", "MakePointGroups.group_points", std::to_string(group_points),
                     ">= 1");
  }
  std::vector<PointGroup> groups;
  first_free = std::max(first_free, 0);
  last_free = std::min(last_free, n - 1);
  if (last_free < first_free) {
    if (n > 0) groups.push_back({0, n});
    return groups;
  }
  if (first_free > 0) groups.push_back({0, first_free});
  const int free = last_free - first_free + 1;
  const int count = (free + group_points - 1) / group_points;
  // Near-equal sizes: the first `free % count` groups get one point more.
  const int base = free / count;
  const int extra = free % count;
  int first = first_free;
  for (int g = 0; g < count; ++g) {
    const int size = base + (g < extra ? 1 : 0);
    groups.push_back({first, size});
    first += size;
  }
  if (last_free + 1 < n) groups.push_back({last_free + 1, n - last_free - 1});
  return groups;
}

// GroupCostFunction's groups come from MakePointGroups (group_points is bounded by
// CeresRefinerOptions::IsValid), so a bad group list is a programming error of the caller, not
// an input: std::invalid_argument (a std::logic_error), not InputError.
GroupCostFunction::GroupCostFunction(std::vector<PointGroup> groups) : groups_(std::move(groups)) {
  if (groups_.empty()) throw std::invalid_argument("GroupCostFunction: no groups");
  first_point_ = groups_.front().first;
  for (std::size_t b = 0; b < groups_.size(); ++b) {
    if (b > 0 && groups_[b].first != groups_[b - 1].first + groups_[b - 1].size) {
      throw std::invalid_argument("GroupCostFunction: groups are not consecutive");
    }
    num_points_ += groups_[b].size;
    mutable_parameter_block_sizes()->push_back(2 * groups_[b].size);
  }
  if (num_points_ > kMaxPoints) {
    throw std::invalid_argument("GroupCostFunction: more than " + std::to_string(kMaxPoints) +
                                " points in one block");
  }
}

int GroupCostFunction::BlockOf(int point) const {
  for (int b = 0; b < static_cast<int>(groups_.size()); ++b) {
    if (point >= groups_[b].first && point < groups_[b].first + groups_[b].size) return b;
  }
  throw std::invalid_argument("GroupCostFunction: point " + std::to_string(point) +
                              " outside the block's groups");
}

bool GroupCostFunction::Evaluate(double const* const* parameters, double* residuals,
                                 double** jacobians) const {
  double x[2 * kMaxPoints];
  {
    double* out = x;
    for (std::size_t b = 0; b < groups_.size(); ++b) {
      out = std::copy(parameters[b], parameters[b] + 2 * groups_[b].size, out);
    }
  }
  const int rows = num_residuals();
  if (jacobians != nullptr) {
    for (std::size_t b = 0; b < groups_.size(); ++b) {
      if (jacobians[b] != nullptr) {
        std::fill(jacobians[b], jacobians[b] + 2 * groups_[b].size * rows, 0.0);
      }
    }
  }
  double local[kMaxTermPoints][2 * kMaxTermResiduals];
  double* local_ptr[kMaxTermPoints];
  const double* q[kMaxTermPoints];
  for (int k = 0; k < kMaxTermPoints; ++k) local_ptr[k] = local[k];
  for (const Entry& e : entries_) {
    for (int k = 0; k < e.num_points; ++k) q[k] = x + e.offset[k];
    if (!e.eval(e.term, q, residuals + e.row, jacobians != nullptr ? local_ptr : nullptr)) {
      return false;
    }
    if (jacobians == nullptr) continue;
    for (int k = 0; k < e.num_points; ++k) {
      double* dst = jacobians[e.block[k]];
      if (dst == nullptr) continue;
      const int stride = 2 * groups_[e.block[k]].size;
      for (int r = 0; r < e.num_residuals; ++r) {
        double* cell = dst + (e.row + r) * stride + e.column[k];
        cell[0] = local[k][2 * r];
        cell[1] = local[k][2 * r + 1];
      }
    }
  }
  return true;
}

namespace {

template <class Term>
void AddBlocks(const std::vector<PlacedTerm<Term>>& placed, double* base, ceres::Problem* problem,
               std::vector<char>* present) {
  std::vector<double*> blocks(Term::kNumPoints);
  for (const PlacedTerm<Term>& t : placed) {
    for (int k = 0; k < Term::kNumPoints; ++k) {
      blocks[k] = base + 2 * t.index[k];
      (*present)[t.index[k]] = 1;
    }
    problem->AddResidualBlock(new TermCostFunction<Term>(t.term), nullptr, blocks);
  }
}

/// Per-point parameter blocks that some residual reads and that are not free: constant.
void SetFixedPointsConstant(const std::vector<char>& present, const ControlLayout& layout,
                            double* base, ceres::Problem* problem) {
  for (int j = 0; j < static_cast<int>(present.size()); ++j) {
    if (present[j] && !layout.IsFree(j)) problem->SetParameterBlockConstant(base + 2 * j);
  }
}

void AddWindowBlocks(const TermList& terms, const ControlLayout& layout, double* base, int n,
                     ceres::Problem* problem) {
  std::vector<char> present(n, 0);
  // A window is a group block over four one-point groups.
  std::vector<std::unique_ptr<GroupCostFunction>> windows;
  for (int w = 0; w + 3 < n; ++w) {
    windows.push_back(std::make_unique<GroupCostFunction>(
        std::vector<PointGroup>{{w, 1}, {w + 1, 1}, {w + 2, 1}, {w + 3, 1}}));
  }
  auto window_of = [&](int first) { return std::min(first, n - 4); };
  for (const auto& t : terms.smoothness) windows[window_of(t.index[0])]->Add(t);
  for (const auto& t : terms.velocity) windows[window_of(t.index[0])]->Add(t);
  for (const auto& t : terms.acceleration) windows[window_of(t.index[0])]->Add(t);
  for (const auto& t : terms.fitness) windows[window_of(t.index[0])]->Add(t);
  for (const auto& t : terms.dynamic_clearance) windows[window_of(t.index[0])]->Add(t);
  for (int w = 0; w < static_cast<int>(windows.size()); ++w) {
    if (windows[w]->empty()) continue;
    for (int k = 0; k < 4; ++k) present[w + k] = 1;
    problem->AddResidualBlock(windows[w].release(), nullptr, base + 2 * w, base + 2 * (w + 1),
                              base + 2 * (w + 2), base + 2 * (w + 3));
  }
  AddBlocks(terms.static_collision, base, problem, &present);
  AddBlocks(terms.esdf_clearance, base, problem, &present);
  SetFixedPointsConstant(present, layout, base, problem);
}

void AddGroupBlocks(const TermList& terms, const ControlLayout& layout, int group_points,
                    double* base, int n, ceres::Problem* problem) {
  const std::vector<PointGroup> groups =
      MakePointGroups(n, layout.first_free, layout.last_free, group_points);
  std::vector<int> group_of(n);
  for (int g = 0; g < static_cast<int>(groups.size()); ++g) {
    for (int k = 0; k < groups[g].size; ++k) group_of[groups[g].first + k] = g;
  }
  // Each term goes to the group of its first point; that group's block reads up to the
  // group of the last point any of its terms reads.
  std::vector<int> last_group(groups.size(), -1);
  terms.ForEach([&](const auto& t, auto) {
    const int g = group_of[t.index.front()];
    last_group[g] = std::max(last_group[g], group_of[t.index.back()]);
  });
  std::vector<std::unique_ptr<GroupCostFunction>> blocks(groups.size());
  for (int g = 0; g < static_cast<int>(groups.size()); ++g) {
    if (last_group[g] < 0) continue;
    blocks[g] = std::make_unique<GroupCostFunction>(
        std::vector<PointGroup>(groups.begin() + g, groups.begin() + last_group[g] + 1));
  }
  terms.ForEach([&](const auto& t, auto) { blocks[group_of[t.index.front()]]->Add(t); });
  std::vector<char> used(groups.size(), 0);
  std::vector<double*> params;
  for (int g = 0; g < static_cast<int>(groups.size()); ++g) {
    if (!blocks[g]) continue;
    params.clear();
    for (int h = g; h <= last_group[g]; ++h) {
      params.push_back(base + 2 * groups[h].first);
      used[h] = 1;
    }
    problem->AddResidualBlock(blocks[g].release(), nullptr, params);
  }
  for (int g = 0; g < static_cast<int>(groups.size()); ++g) {
    if (used[g] && !layout.IsFree(groups[g].first)) {
      problem->SetParameterBlockConstant(base + 2 * groups[g].first);
    }
  }
}

}  // namespace

void AddTermBlocks(const TermList& terms, const ControlLayout& layout, CeresBlockLayout block_layout,
                   int group_points, Eigen::Matrix2Xd* q, ceres::Problem* problem) {
  double* base = q->data();
  const int n = static_cast<int>(q->cols());
  switch (block_layout) {
    case CeresBlockLayout::kPerGroup:
      AddGroupBlocks(terms, layout, group_points, base, n, problem);
      return;
    case CeresBlockLayout::kPerWindow:
      AddWindowBlocks(terms, layout, base, n, problem);
      return;
    case CeresBlockLayout::kPerTerm: {
      std::vector<char> present(n, 0);
      AddBlocks(terms.smoothness, base, problem, &present);
      AddBlocks(terms.velocity, base, problem, &present);
      AddBlocks(terms.acceleration, base, problem, &present);
      AddBlocks(terms.fitness, base, problem, &present);
      AddBlocks(terms.dynamic_clearance, base, problem, &present);
      AddBlocks(terms.static_collision, base, problem, &present);
      AddBlocks(terms.esdf_clearance, base, problem, &present);
      SetFixedPointsConstant(present, layout, base, problem);
      return;
    }
  }
}

bool CeresBlockLayoutFromString(const std::string& name, CeresBlockLayout* layout) {
  return internal::FromName(name, kCeresBlockLayoutNames, layout);
}

}  // namespace stwp::backend
