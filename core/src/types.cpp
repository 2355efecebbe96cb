#include "stwp/core/types.hpp"

#include <sstream>

namespace stwp {

namespace {
std::string Compose(const std::string& file, const std::string& field, const std::string& value,
                    const std::string& reason) {
  std::ostringstream os;
  os << (file.empty() ? "<input>" : file) << ": field '" << field << "'";
  if (!value.empty()) os << " = " << value;
  os << ": " << reason;
  return os.str();
}
}  // namespace

InputError::InputError(const std::string& file, const std::string& field, const std::string& value,
                       const std::string& reason)
    : std::runtime_error(Compose(file, field, value, reason)),
      file_(file),
      field_(field),
      value_(value) {}

std::string FormatNumber(double x) {
  if (std::isnan(x)) return "nan";
  if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
  std::ostringstream os;
  os.precision(10);
  os << x;
  return os.str();
}

}  // namespace stwp
