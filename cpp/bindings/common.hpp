#pragma once
// Every caster the bindings use, in one place, and the array helpers they share.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>
#include <vector>

namespace bezga::py {

namespace pyb = pybind11;
// C-contiguous float64 arrays: numpy converts (and copies) anything else on the way in.
using DoubleArray = pyb::array_t<double, pyb::array::c_style | pyb::array::forcecast>;

// A numpy-style shape in words: "(3,)", "(2, 4)".
std::string shape_text(const pyb::ssize_t* shape, pyb::ssize_t ndim);

// Raise ValueError unless `array` has exactly `ndim` dimensions with the given trailing shape.
void require_shape(const DoubleArray& array, const char* name, std::initializer_list<pyb::ssize_t> trailing, int ndim);

// An Eigen matrix or vector as a new numpy array: (rows,) for a column vector type, else (rows, cols).
template <class Matrix>
pyb::array_t<bool> as_bool_array(const Matrix& m) {
  std::vector<pyb::ssize_t> shape{pyb::ssize_t(m.rows())};
  if (Matrix::ColsAtCompileTime != 1) shape.push_back(pyb::ssize_t(m.cols()));
  pyb::array_t<bool> out(shape);
  bool* p = out.mutable_data();
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) *p++ = m(i, j) != 0;
  return out;
}

template <class Matrix>
pyb::array_t<double> as_double_array(const Matrix& m) {
  std::vector<pyb::ssize_t> shape{pyb::ssize_t(m.rows())};
  if (Matrix::ColsAtCompileTime != 1) shape.push_back(pyb::ssize_t(m.cols()));
  pyb::array_t<double> out(shape);
  double* p = out.mutable_data();
  for (Eigen::Index i = 0; i < m.rows(); ++i)
    for (Eigen::Index j = 0; j < m.cols(); ++j) *p++ = m(i, j);
  return out;
}

void wrap_robot(pyb::module_& m);
void wrap_planner(pyb::module_& m);
void wrap_result(pyb::module_& m);
void wrap_executable(pyb::module_& m);
void wrap_roadmap(pyb::module_& m);
void wrap_trajectory(pyb::module_& m);
void wrap_mesh_distance(pyb::module_& m);
void wrap_cell(pyb::module_& m);
void wrap_redundant(pyb::module_& m);

}  // namespace bezga::py
