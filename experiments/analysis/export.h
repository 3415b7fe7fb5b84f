// `pendubench export DIR --format ioh --out OUT`: a run folder in the IOHprofiler layout (the
// IOHexperimenter v2 analyzer logger's), so IOHanalyzer can load a suite.
//
// One algorithm folder per variant label, one "function" per case family (function_id: 1-based in
// the order families first appear in runs.csv; a listed case has IOH instance 1, a generated
// instance k its k), one dimension per scenario:
//   OUT/LABEL/IOHprofiler_fID_FAMILY.json           suite, function, algorithm, scenarios and runs:
//                                                   instance, evals (the run's cost), best {evals,
//                                                   y, x}, and the run attributes verified_ft, success
//   OUT/LABEL/data_fID_FAMILY/IOHprofiler_fID_DIMn.dat   per run a header "evaluations raw_y", then
//                                                   the anytime trace: cost, best-so-far ft
// Evaluations are the rollout cost (a Jacobian counts n + 1); raw_y is the fast integrator's ft
// (minimised). best.x is the run's free parameters in theta's order (the scenario's dimension of
// them; names from the manifest's resolved instances). Runs
// without a trace point (an exception before the first evaluation) are left out and counted.
#pragma once

#include <string>
#include <vector>

namespace pendubench {

struct ExportOutcome {
  std::vector<std::string> files;  // written
  int runs = 0;                    // exported
  int skipped = 0;                 // without a trace
};

// Throws std::invalid_argument when DIR lacks the run files or OUT is not empty.
ExportOutcome ExportIoh(const std::string& dir, const std::string& out);

}  // namespace pendubench
