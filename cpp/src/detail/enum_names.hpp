#pragma once
// Private helper: an enum's names live in one table of (value, name) pairs, read both ways here.
// A text that names no value is refused with every name listed, in the form the core's other
// messages take: "ga.objective must be 'paper' or 'executable', got 'fastest'".
#include <array>
#include <cstddef>
#include <string>
#include <string_view>
#include <utility>

#include "bezga/core/error.hpp"

namespace bezga::detail {

template <class Enum, std::size_t N>
using NameTable = std::array<std::pair<Enum, const char*>, N>;

template <class Enum, std::size_t N>
const char* name_of(const NameTable<Enum, N>& table, Enum value, const char* unknown) noexcept {
  for (const auto& [v, name] : table)
    if (v == value) return name;
  return unknown;
}

template <class Enum, std::size_t N>
Enum parse_name(const NameTable<Enum, N>& table, std::string_view text, const char* field) {
  for (const auto& [v, name] : table)
    if (text == name) return v;
  std::string names;
  for (std::size_t i = 0; i < N; ++i)
    names += (i == 0 ? "'" : i + 1 == N ? " or '" : ", '") + std::string(table[i].second) + "'";
  throw_invalid(field, " must be ", names, ", got '", std::string(text), "'");
}

}  // namespace bezga::detail
