#pragma once
// Basic types shared by every stwp module.
#include <Eigen/Core>

#include <cmath>
#include <stdexcept>
#include <string>

namespace stwp {

using Vec2 = Eigen::Vector2d;
using Vec2i = Eigen::Vector2i;

/// Thrown for bad user input: a malformed map, scenario or problem file, a bad value.
/// what() always names the file (or "<input>"), the field and the offending value.
class InputError : public std::runtime_error {
 public:
  InputError(const std::string& file, const std::string& field, const std::string& value,
             const std::string& reason);
  const std::string& file() const { return file_; }
  const std::string& field() const { return field_; }
  const std::string& value() const { return value_; }

 private:
  std::string file_, field_, value_;
};

/// Wraps an angle to (-pi, pi].
inline double WrapAngle(double a) {
  constexpr double kPi = 3.14159265358979323846;
  a = std::fmod(a + kPi, 2.0 * kPi);
  if (a <= 0.0) a += 2.0 * kPi;
  return a - kPi;
}

/// 2-D cross product (z component).
inline double Cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

/// True when every coefficient is finite.
template <typename Derived>
bool AllFinite(const Eigen::MatrixBase<Derived>& m) {
  return m.allFinite();
}

/// Formats a number the way error messages show it ("nan", "inf", "0.3").
std::string FormatNumber(double x);

}  // namespace stwp
