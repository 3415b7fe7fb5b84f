#include "python/suite_runner.h"

#include <pybind11/stl.h>

#include <atomic>
#include <csignal>
#include <mutex>
#include <set>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "experiments/suite/runner.h"
#include "experiments/suite/suite.h"
#include "optimizers/optimizer.h"
#include "python/objective_handle.h"

namespace pendubench::python {
namespace {

// A Python function as an Optimizer. It is called as fn(objective, context) with the GIL held
// (the Objective releases it while C++ computes) and may return None or a dict with status (a
// Status name), message, backend_code and backend_reason. pendubench.RunStopped ends the run as
// the Objective says (budget or target); any other exception is a backend_error run. A function
// with a true attribute `takes_start` is a local method: the run contract gives it context.start;
// one with a true `seed_independent` ignores context.seed, so a suite runs it once per instance.
class PythonOptimizer final : public Optimizer {
 public:
  PythonOptimizer(std::string module, std::string function, bool takes_start)
      : module_(std::move(module)), function_(std::move(function)), takes_start_(takes_start) {}
  bool takes_start() const override { return takes_start_; }

 private:
  SearchOutcome Search(Objective& objective, const RunContext& run) const override {
    SearchOutcome outcome(Status::kConverged, "the function returned");
    py::gil_scoped_acquire gil;
    auto* handle = new ObjectiveHandle;
    handle->objective = &objective;
    handle->problem = py::none();
    py::object lent = py::cast(handle, py::return_value_policy::take_ownership);
    try {
      py::object out = py::module_::import(module_.c_str()).attr(function_.c_str())(lent, run);
      if (!out.is_none()) {
        const py::dict d = out.cast<py::dict>();
        if (d.contains("status")) outcome.status = StatusFromString(d["status"].cast<std::string>());
        if (d.contains("message")) outcome.message = py::str(d["message"]).cast<std::string>();
        if (d.contains("backend_code")) outcome.backend_code = d["backend_code"].cast<int>();
        if (d.contains("backend_reason")) outcome.backend_reason = py::str(d["backend_reason"]).cast<std::string>();
      }
    } catch (py::error_already_set& e) {
      if (e.matches(RunStoppedType())) {
        outcome = SearchOutcome(Status::kBudgetExhausted);  // CompleteRun says which: budget or target
      } else {
        outcome =
            SearchOutcome(Status::kBackendError, "python " + py::str(e.type().attr("__name__")).cast<std::string>() +
                                                     ": " + py::str(e.value()).cast<std::string>());
      }
    } catch (const std::exception& e) {  // a bad return value (unknown status, not a dict)
      outcome = SearchOutcome(Status::kBackendError,
                              "python optimizer " + module_ + ":" + function_ + " returned a bad outcome: " + e.what());
    }
    py::gil_scoped_release release;
    handle->Close();  // a kept reference cannot reach the run's Objective after the run
    return outcome;
  }

  std::string module_, function_;
  bool takes_start_;
};

// "MODULE:FUNCTION", importable now: bad input is refused before any run.
struct PythonTarget {
  std::string module, function;
  bool takes_start = false, seed_independent = false;  // the function's attributes of those names
};

PythonTarget CheckTarget(const std::string& label, const std::string& target) {
  const size_t colon = target.find(':');
  if (colon == std::string::npos || colon == 0 || colon + 1 == target.size() ||
      target.find(':', colon + 1) != std::string::npos)
    throw std::invalid_argument("--optimizer " + label + "=" + target + ": expected LABEL=MODULE:FUNCTION");
  const std::string module = target.substr(0, colon), function = target.substr(colon + 1);
  try {
    py::object fn = py::module_::import(module.c_str()).attr(function.c_str());
    if (!PyCallable_Check(fn.ptr())) throw std::invalid_argument("not callable");
    auto flag = [&](const char* name) { return py::bool_(py::getattr(fn, name, py::bool_(false))).cast<bool>(); };
    return {module, function, flag("takes_start"), flag("seed_independent")};
  } catch (const std::exception& e) {
    throw std::invalid_argument("--optimizer " + label + "=" + target + ": cannot use " + target + " (" + e.what() +
                                ")");
  }
}

void RegisterOnce(const std::string& name, const PythonTarget& target) {
  static std::mutex mu;
  static std::set<std::string> done;
  std::lock_guard<std::mutex> lock(mu);
  if (!done.insert(name).second) return;
  OptimizerInfo info;
  info.name = name;
  info.description = "the Python function " + target.module + ":" + target.function;
  info.family = "python";
  info.needs_bounds = false;
  info.local = target.takes_start;
  info.seed_independent = target.seed_independent;
  RegisterOptimizer(std::move(info), [target](const OptionMap& options) -> std::unique_ptr<Optimizer> {
    if (!options.empty()) throw OptionError("python optimizers take no suite options");
    return std::make_unique<PythonOptimizer>(target.module, target.function, target.takes_start);
  });
}

bool ValidLabel(const std::string& s) {
  if (s.empty()) return false;
  for (char c : s)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-' && c != '.') return false;
  return true;
}

std::atomic<bool> g_stop{false};

extern "C" void OnSuiteSignal(int) {
  g_stop.store(true);
  std::signal(SIGINT, SIG_DFL);  // a second Ctrl-C kills at once; --resume picks up the rest
  std::signal(SIGTERM, SIG_DFL);
}

using Variant = std::pair<std::string, std::string>;  // label, MODULE:FUNCTION

py::dict RunSuite(const std::string& suite_path, const std::vector<Variant>& variants, const std::string& out_dir,
                  int jobs, const std::string& shard, bool resume, bool progress, const std::string& command_line) {
  Suite suite = LoadSuite(suite_path);
  RunnerOptions o;
  if (variants.empty()) throw std::invalid_argument("give at least one --optimizer LABEL=MODULE:FUNCTION");
  for (const auto& [label, target] : variants) {
    if (!ValidLabel(label))
      throw std::invalid_argument("--optimizer " + label + "=" + target +
                                  ": the label must be letters, digits, '_', '-' or '.'");
    for (const OptimizerVariant& v : suite.variants)
      if (v.label == label)
        throw std::invalid_argument("--optimizer " + label + ": the label is taken in " + suite_path);
    const PythonTarget checked = CheckTarget(label, target);
    const std::string name = "python:" + target;
    RegisterOnce(name, checked);
    OptimizerVariant v;
    v.label = label;
    v.optimizer = name;
    v.seed_independent = checked.seed_independent;
    suite.variants.push_back(std::move(v));
    o.labels.push_back(label);
  }
  if (jobs < 1) throw std::invalid_argument("--jobs must be >= 1");
  o.out_dir = out_dir.empty() ? suite.output : out_dir;
  o.jobs = jobs;
  o.shard = ParseShard(shard);
  o.resume = resume;
  o.progress = progress;
  o.stop = &g_stop;
  o.command_line = command_line;

  g_stop.store(false);
  const auto old_int = std::signal(SIGINT, OnSuiteSignal);
  const auto old_term = std::signal(SIGTERM, OnSuiteSignal);
  SweepOutcome r;
  try {
    py::gil_scoped_release release;
    r = RunSweep(suite, o);
  } catch (...) {
    std::signal(SIGINT, old_int);
    std::signal(SIGTERM, old_term);
    throw;
  }
  std::signal(SIGINT, old_int);
  std::signal(SIGTERM, old_term);
  py::dict d;
  d["out_dir"] = o.out_dir;
  d["shard_runs"] = r.shard_runs;
  d["already_done"] = r.already_done;
  d["finished"] = r.finished;
  d["unsuccessful"] = r.unsuccessful;
  d["errors"] = r.errors;
  d["interrupted"] = r.interrupted;
  d["wall_s"] = r.wall_s;
  return d;
}

}  // namespace

void BindSuiteRunner(py::module_& m) {
  m.def("run_suite", &RunSuite, py::arg("suite"), py::arg("variants"), py::arg("out"), py::arg("jobs") = 1,
        py::arg("shard") = "1/1", py::arg("resume") = false, py::arg("progress") = true, py::arg("command_line") = "",
        R"(Runs a suite file's instances and repetitions with Python optimizers through the C++ runner.

variants: (label, "MODULE:FUNCTION") each; only their runs run, numbered after the
file's own runs, so the folder merges with a C++ run of the same file (`pendubench merge`).
Returns the sweep's outcome as a dict. Ctrl-C finishes the running runs; `resume` continues.)");
}

}  // namespace pendubench::python
