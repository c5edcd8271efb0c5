// Planner bindings: filled in once the C++ planner lands (issue 3).
#include "common.hpp"

namespace bezga::py {
void wrap_planner(pyb::module_&) {}
}  // namespace bezga::py
