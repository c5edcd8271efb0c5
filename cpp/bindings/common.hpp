#pragma once
// Every caster the bindings use, in one place, and the array helpers they share.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>

namespace bezga::py {

namespace pyb = pybind11;
// C-contiguous float64 arrays: numpy converts (and copies) anything else on the way in.
using DoubleArray = pyb::array_t<double, pyb::array::c_style | pyb::array::forcecast>;

// Raise ValueError unless `array` has exactly `ndim` dimensions with the given trailing shape.
void require_shape(const DoubleArray& array, const char* name, std::initializer_list<pyb::ssize_t> trailing, int ndim);

void wrap_robot(pyb::module_& m);
void wrap_planner(pyb::module_& m);
void wrap_executable(pyb::module_& m);

}  // namespace bezga::py
