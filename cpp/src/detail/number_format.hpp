#pragma once
// Private helpers: the core's one set of number formatters for messages and reasons.
//  * shortest: a value the user gave, in its shortest round-trip form ("0.4", not
//    "0.40000000000000002" as a precision-17 stream would print), so the message names it exactly;
//  * fixed / significant / degrees: a measured value, rounded for reading;
//  * format: a whole sentence by a printf pattern.
#include <array>
#include <charconv>
#include <cstdio>
#include <string>

#include "bezga/core/math.hpp"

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

// printf's pattern applied to args, at any length.
template <class... Args>
std::string format(const char* pattern, Args... args) {
  const int length = std::snprintf(nullptr, 0, pattern, args...);
  if (length <= 0) return {};
  std::string text(static_cast<std::size_t>(length) + 1, '\0');
  std::snprintf(text.data(), text.size(), pattern, args...);
  text.pop_back();  // the terminating zero
  return text;
}

// value with `decimals` digits after the point (printf "%.*f"): fixed(0.123456, 3) = "0.123".
inline std::string fixed(double value, int decimals) { return format("%.*f", decimals, value); }

// value to `digits` significant digits (printf "%.*g"): significant(0.0123456, 3) = "0.0123".
inline std::string significant(double value, int digits) { return format("%.*g", digits, value); }

// An angle in radians as degrees with one decimal: degrees(kPi / 2) = "90.0".
inline std::string degrees(double radians) { return fixed(radians * 180.0 / kPi, 1); }

}  // namespace bezga::detail
