#pragma once
// A PNG picture of one refinement: the map around the problem (walls black, the robot-radius
// inflation grey), the initial control polygon (red), the {p, v} pairs (green), the refined
// curve (blue) and its control points, the predicted obstacles at t = 0 (orange).
#include <string>

#include "stwp/backend/refine_problem.hpp"
#include "stwp/backend/refine_result.hpp"

namespace stwp::refine {

void WriteRefinePicture(const backend::RefineProblem& problem, const backend::RefineResult& result,
                        const std::string& path);

}  // namespace stwp::refine
