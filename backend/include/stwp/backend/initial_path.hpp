#pragma once
// Initial splines for the refinement: from the front-end's timed path, or a straight
// rest-to-rest line (the EGO-Planner benchmark's initial guess).
#include <vector>

#include "stwp/core/bspline.hpp"
#include "stwp/core/types.hpp"

namespace stwp::backend {

/// Resamples a timed path (times strictly increasing, >= 2 points) at t0 + k ts by linear
/// interpolation (the last sample at the end time) and fits a cubic B-spline with start
/// velocity/acceleration v0, a0 and rest at the end (UniformBspline::FitCubic; the span is
/// adjusted so the samples end exactly at the last time). Throws InputError for bad input.
UniformBspline SplineFromTimedPath(const std::vector<Vec2>& points,
                                   const std::vector<double>& times, double ts, const Vec2& v0,
                                   const Vec2& a0);

/// A straight line from start to goal with a rest-to-rest quintic time scaling whose peak
/// speed is peak_speed (duration 1.875 |goal - start| / peak_speed), sampled every ~ts and
/// fitted as a cubic B-spline. Throws InputError for ts or peak_speed <= 0.
UniformBspline RestToRestLine(const Vec2& start, const Vec2& goal, double ts, double peak_speed);

}  // namespace stwp::backend
