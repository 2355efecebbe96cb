#pragma once
// Small hand-made worlds shared by the tests: a free room with a one-cell border wall.
#include <cmath>

#include "stwp/core/occupancy_grid.hpp"

namespace stwp::testing {

/// A free room [0, w] x [0, h] (cells of `res` metres, origin (0, 0)) with a one-cell wall
/// all around.
inline OccupancyGrid WalledRoom(double w, double h, double res = 0.05) {
  const int nx = static_cast<int>(std::lround(w / res));
  const int ny = static_cast<int>(std::lround(h / res));
  OccupancyGrid g(nx, ny, res, Vec2::Zero());
  for (int x = 0; x < nx; ++x) {
    g.set(x, 0, Cell::kOccupied);
    g.set(x, ny - 1, Cell::kOccupied);
  }
  for (int y = 0; y < ny; ++y) {
    g.set(0, y, Cell::kOccupied);
    g.set(nx - 1, y, Cell::kOccupied);
  }
  return g;
}

}  // namespace stwp::testing
