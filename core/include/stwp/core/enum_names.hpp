#pragma once
// One name table per enum. Each enum's header holds
//   inline constexpr EnumName<E> kENames[] = {{E::kA, "a"}, ...};
//   inline const char* ToString(E value) { return NameOf(kENames, value); }
// and every name-to-value lookup (FromName, the experiment's option table) reads the same
// table, so the printed and the parsed names cannot disagree. Names are lower snake_case.
#include <cstddef>
#include <string>

namespace stwp {

/// One row of an enum's name table.
template <class Enum>
struct EnumName {
  Enum value;
  const char* name;
};

/// The name of `value` in `table`; "unknown" when the table has no row for it.
template <class Enum, std::size_t N>
constexpr const char* NameOf(const EnumName<Enum> (&table)[N], Enum value) {
  for (const EnumName<Enum>& row : table) {
    if (row.value == value) return row.name;
  }
  return "unknown";
}

/// The value named `name` in `table`; false, *out untouched, when no row has that name.
template <class Enum, std::size_t N>
bool FromName(const std::string& name, const EnumName<Enum> (&table)[N], Enum* out) {
  for (const EnumName<Enum>& row : table) {
    if (name == row.name) {
      *out = row.value;
      return true;
    }
  }
  return false;
}

}  // namespace stwp
