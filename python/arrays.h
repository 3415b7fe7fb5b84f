// numpy arrays from C++ vectors: one copy each way, shared by the module's functions and the
// Objective's methods.
#pragma once

#include <pybind11/numpy.h>

#include <algorithm>
#include <span>
#include <vector>

namespace pendubench::python {

inline pybind11::array_t<double> ToArray(std::span<const double> v) {
  pybind11::array_t<double> a(static_cast<pybind11::ssize_t>(v.size()));
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

// A rows x cols array from row-major values.
inline pybind11::array_t<double> Matrix(const std::vector<double>& v, int rows, int cols) {
  pybind11::array_t<double> a({rows, cols});
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

}  // namespace pendubench::python
