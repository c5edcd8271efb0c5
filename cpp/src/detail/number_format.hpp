#pragma once
// Private helper: doubles in error messages in their shortest round-trip form
// ("0.4", not "0.40000000000000002" as a precision-17 stream would print).
#include <array>
#include <charconv>
#include <string>

namespace bezga::detail {

inline std::string shortest(double value) {
  std::array<char, 32> buffer{};
  const auto [end, ec] = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  if (ec != std::errc()) return "?";
  return std::string(buffer.data(), end);
}

// "(x, y, z)" for a 3-vector.
template <class Vector>
std::string shortest3(const Vector& v) {
  return "(" + shortest(v[0]) + ", " + shortest(v[1]) + ", " + shortest(v[2]) + ")";
}

}  // namespace bezga::detail
