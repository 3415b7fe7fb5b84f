// The Python face of a core Objective: numpy in and out, the GIL released while C++ computes, one
// call at a time (a mutex: Objective is not thread-safe), and pendubench.RunStopped once the run is
// over. Owned (built from Python) or lent by a suite run, which closes it when the run ends so a
// kept reference cannot outlive the run's Objective.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>

#include "core/objective.h"
#include "core/parallel.h"

namespace pendubench::python {

namespace py = pybind11;
using Vector = py::array_t<double, py::array::c_style | py::array::forcecast>;

// Raised (as pendubench.RunStopped) by every evaluation once the budget is spent or the target
// reached; the evaluation that crosses the limit still runs, as in C++ runs.
class RunStopped : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ObjectiveHandle {
  std::unique_ptr<ThreadPool> pool;  // owned handles only
  std::unique_ptr<Objective> owned;  // owned handles only
  Objective* objective = nullptr;    // null once the lending run has ended
  py::object problem;                // the Python problem of an owned handle; None when lent
  std::mutex mu;

  Objective& Get() {
    if (!objective) throw std::runtime_error("this Objective belonged to a suite run that has ended");
    return *objective;
  }
  void Close() {
    std::lock_guard<std::mutex> lock(mu);
    objective = nullptr;
  }
};

// Registers the Objective class (and RunStopped) on the module.
void BindObjective(py::module_& m);
// pendubench.RunStopped, once BindObjective has run.
py::handle RunStoppedType();

// theta as a span of n doubles; ValueError naming the expected length otherwise.
std::span<const double> ThetaSpan(const Vector& theta, int n, const char* what = "theta");

}  // namespace pendubench::python
