#pragma once
// Which objective a plan maximises (GAConfig::objective): the names live in one table
// (objective.cpp), and strings appear only where a user writes or reads one.
#include <string_view>

namespace bezga {

enum class ObjectiveKind {
  paper,       // the paper's fitness, equation (7) (objective.hpp)
  executable,  // coverage, then whole-arm clearance, then joint length (objective_executable.hpp)
};

// "paper", "executable".
const char* to_string(ObjectiveKind kind) noexcept;
// The inverse of to_string; InvalidArgument naming ga.objective and the value otherwise.
ObjectiveKind parse_objective_kind(std::string_view name);

}  // namespace bezga
