#pragma once
// An executable-path analysis as the dict python/bezga/executable.py builds its report from
// (wrap_executable.cpp), for every binding that hands one back.
#include "bezga/analysis/executable.hpp"
#include "common.hpp"

namespace bezga::py {

pyb::dict report_dict(const ExecutableReport& r);

}  // namespace bezga::py
