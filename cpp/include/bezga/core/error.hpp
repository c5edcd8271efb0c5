#pragma once
// One family of exceptions for the whole core.
//
// InvalidArgument derives from std::invalid_argument, so pybind11 turns it into ValueError
// without any glue; its message names the field and the value that were wrong.
#include <sstream>
#include <stdexcept>
#include <string>

namespace bezga {

class InvalidArgument : public std::invalid_argument {
 public:
  explicit InvalidArgument(const std::string& what) : std::invalid_argument(what) {}
};

// Thrown by a planner whose cancel flag was raised; carries nothing: the partial result
// is returned through the normal path (PlanResult::interrupted).
class Cancelled : public std::runtime_error {
 public:
  Cancelled() : std::runtime_error("planning was cancelled") {}
};

namespace detail {
template <class... Parts>
std::string concat(const Parts&... parts) {
  std::ostringstream out;
  out.precision(17);
  (out << ... << parts);
  return out.str();
}
}  // namespace detail

// throw_invalid("scenario.points", " must be at least 2, got ", n)
template <class... Parts>
[[noreturn]] void throw_invalid(const Parts&... parts) {
  throw InvalidArgument(detail::concat(parts...));
}

}  // namespace bezga
