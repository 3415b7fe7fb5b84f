// Python optimizers in suites: a Python function `f(objective, context)` becomes a registered
// optimizer ("python:MODULE:FUNCTION") and runs through the C++ suite runner, so its runs get the
// same run list, seeds, starts, verification and runs.csv / trace.csv / manifest.json rows.
#pragma once

#include <pybind11/pybind11.h>

namespace pendubench::python {

// Registers run_suite on the module.
void BindSuiteRunner(pybind11::module_& m);

}  // namespace pendubench::python
