#pragma once
// Real roots of low-degree polynomials, used by the hybrid A* heuristic (the quartic of
// docs/global.md, "Heuristic") and by tests.
#include <vector>

namespace stwp {

/// Highest polynomial degree RealPolynomialRoots accepts.
constexpr int kMaxRootFinderDegree = 8;

/// Real roots of c[0] + c[1] x + ... + c[n] x^n, ascending; a multiple root appears once.
/// Leading zero coefficients are dropped (an all-zero or constant polynomial has no roots).
/// Method: the real roots of the derivative split the line into monotone pieces (recursively,
/// down to the closed-form quadratic); each piece whose ends differ in sign holds exactly one
/// root, found by safeguarded Newton (Newton steps kept inside the bracket, else bisection).
/// A critical point where the polynomial vanishes to rounding is a multiple root. Writes at
/// most `degree` roots to `roots` and returns their count. Requires degree <=
/// kMaxRootFinderDegree and finite coefficients (returns -1 otherwise).
int RealPolynomialRoots(const double* coefficients, int degree, double* roots);

/// Convenience overload; coefficients in ascending order of power.
std::vector<double> RealPolynomialRoots(const std::vector<double>& coefficients);

}  // namespace stwp
