#pragma once
// The exact disc-versus-squares test for one fixed radius, with per-cell tables built once
// per map (O(cells)) so that most queries cost O(1).
//
// A point p is clear when it lies inside the map and the disc of `radius` around it overlaps
// no blocked cell square of map.raw (the outside of the map counts as blocked): the answer
// of StaticMap::DiscClear, exactly. Per raw cell the table holds a lower bound of the exact
// square distance over the whole cell (the raw ESDF at the centre minus 0.9143 cells: at a
// free centre the exact value is at least the ESDF minus (1/sqrt(2) - 1/2) cells, and it is
// 1-Lipschitz), which decides most points at once. Below it: when the radius is smaller than
// a cell, the disc can only reach the 8 neighbours, whose blocked ones are kept per cell and
// tested exactly in closed form (sides: the shared edge, corners: the shared corner);
// otherwise StaticMap's four-centre bound and its boundary scan.
#include <cstdint>
#include <memory>
#include <vector>

#include "stwp/core/static_map.hpp"
#include "stwp/core/types.hpp"

namespace stwp {

class DiscTest {
 public:
  DiscTest() = default;
  /// `map` must outlive the test; radius >= 0. For radius > 0 the answer is
  /// StaticMap::DiscClear(p, radius) = StaticMap::SweepClear(p, p, radius) exactly. (For
  /// radius 0 a point is clear when its half-open cell is free; DiscClear(p, 0) also calls a
  /// point on the edge of a blocked square clear.)
  DiscTest(const StaticMap* map, double radius);
  /// The same test for another radius, sharing this test's per-cell tables (they do not
  /// depend on the radius) when they serve it; built anew only when `radius` is below a cell
  /// and this test kept no neighbour masks.
  DiscTest WithRadius(double radius) const;

  /// Exact; on success *lower is a lower bound of the exact square distance at p (so every
  /// point within *lower - radius of p is clear too).
  bool Clear(const Vec2& p, double* lower) const;
  bool Clear(const Vec2& p) const {
    double lower = 0.0;
    return Clear(p, &lower);
  }
  /// Clear(centre of raw cell (ix, iy)), the same answer, mostly from the ESDF alone: at a
  /// free centre the exact square distance lies in [ESDF - (1/sqrt(2) - 1/2) cells, ESDF].
  bool CentreClear(int ix, int iy) const;
  /// CentreClear for every raw cell whose `candidate` entry (row-major, one per cell) is
  /// non-zero, 0 elsewhere; the same answers. Centres the ESDF bounds leave open are decided
  /// from the nearest blocked cell of each row within reach (exact integer geometry of the
  /// lattice: a centre's distance to the square (dx, dy) cells away is
  /// sqrt(max(|dx| - 1/2, 0)^2 + max(|dy| - 1/2, 0)^2) cells), ties by CentreClear itself.
  std::vector<std::uint8_t> CentresClear(const std::vector<std::uint8_t>& candidate) const;
  double radius() const { return radius_; }

 private:
  const StaticMap* map_ = nullptr;
  // The centre of free raw cell i from the ESDF alone: 1 clear, 0 not clear, -1 undecided
  // (at a free centre the exact square distance lies in [ESDF - (1/sqrt(2) - 1/2) cells, ESDF]).
  int CentreFromEsdf(std::size_t i) const;
  double radius_ = 0.0;
  Vec2 min_ = Vec2::Zero(), max_ = Vec2::Zero();
  bool small_disc_ = false;
  struct Tables {
    std::vector<float> cell_lower;          // per raw cell; -inf in a blocked square
    std::vector<std::uint16_t> cell_mask;   // blocked 8 neighbours; only for small discs
  };
  std::shared_ptr<const Tables> tables_;
  const float* cell_lower_ = nullptr;
  const std::uint16_t* cell_mask_ = nullptr;
};

}  // namespace stwp
