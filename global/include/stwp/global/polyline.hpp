#pragma once
// Polyline utilities for global paths.
#include <vector>

#include "stwp/core/types.hpp"

namespace stwp {

/// Sum of segment lengths.
double PolylineLength(const std::vector<Vec2>& points);

/// Points every `spacing` metres of arc length along the polyline, always including the first
/// and the last point. spacing > 0 (else the input is returned).
std::vector<Vec2> ResamplePolyline(const std::vector<Vec2>& points, double spacing);

}  // namespace stwp
