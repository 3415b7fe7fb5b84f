// The one optimizer interface. Every backend evaluates only through the Objective, returns a
// Result whose status says why it stopped, and is created by name from the registry.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/objective.h"
#include "core/problem.h"
#include "optimizers/options.h"

namespace pendubench {

enum class Status {
  kTargetReached,     // best ft (fast integrator) <= eps0
  kConverged,         // the method's own convergence test fired (a local minimum, a small step)
  kBudgetExhausted,   // rollout cost or wall time spent
  kStalled,           // no progress for the method's patience, or its generation limit
  kNumericalFailure,  // non-finite values stopped the method
  kBackendError,      // the library reported an error or threw
  kInvalidOptions,    // options refused before any evaluation
};
const char* ToString(Status s);
// Parses the names ToString gives; throws std::invalid_argument otherwise.
Status StatusFromString(std::string_view s);

// What a run is given besides the Objective (which carries the problem and the budget).
struct RunContext {
  uint64_t seed = 1;                    // every random draw of the run derives from this
  std::optional<std::vector<double>> start;  // a starting point for local methods; none: the layout's midpoint
  bool verify = true;                   // re-simulate the best point with the reference integrator
};

struct Result {
  Status status = Status::kBackendError;
  std::string message;             // human-readable stop reason
  std::vector<double> theta;       // best point found (free parameters); empty if none
  double ft = Problem::kFailureFitness;  // best ft by the fast integrator
  TerminalReport verified;         // the reference integrator's report of theta
  bool success = false;            // verified.ok and verified.ft <= eps0
  long rollouts = 0, derivative_rollouts = 0, cost = 0;
  double wall_s = 0, cpu_s = 0;
  int backend_code = 0;            // the library's own return code, where it has one
  std::string backend_reason;      // ... and its name

  // One paragraph: status, verified ft, terminal errors, tf, counts, time.
  std::string BriefReport() const;
};

class Optimizer {
 public:
  virtual ~Optimizer() = default;
  virtual Result Minimize(Objective& objective, const RunContext& run) const = 0;
  // The most cost the method spends between two looks at objective.Stop(): a population, or one
  // Jacobian (n + 1). A run may overshoot its budget by at most this much.
  virtual long MaxBatchCost(int dimension) const { return dimension + 1; }
};

// What the registry knows about an optimizer.
struct OptimizerInfo {
  std::string name;         // "pso", "pagmo.cmaes", "nlopt.ln_bobyqa", "ceres.lm", ...
  std::string description;  // one line
  std::string family;       // "paper", "pagmo", "nlopt", "ceres", "ipopt", "meta"
  bool needs_bounds = true;
  bool uses_gradient = false;
  bool uses_constraints = false;
  bool local = false;       // starts from RunContext::start (or the midpoint) rather than sampling the box
  bool serial_only = false; // never two runs at once in one process (Ipopt's MUMPS is not thread-safe)
  std::vector<OptionDoc> options;
};

// Creates an optimizer from options; throws OptionError naming the bad option.
using OptimizerFactory = std::function<std::unique_ptr<Optimizer>(const OptionMap& options)>;

void RegisterOptimizer(OptimizerInfo info, OptimizerFactory factory);

// The common case: an optimizer Impl constructed from an options struct Options with a static
// Fields() table. Fills info.options from the defaults and registers a factory that applies the
// user's values (errors name info.name) and builds Impl.
template <class Options, class Impl>
void RegisterWithOptions(OptimizerInfo info) {
  info.options = Options::Fields().Describe(Options{});
  const std::string name = info.name;
  RegisterOptimizer(std::move(info), [name](const OptionMap& values) -> std::unique_ptr<Optimizer> {
    Options o;
    Options::Fields().Apply(name, values, &o);
    return std::make_unique<Impl>(o);
  });
}
const std::vector<OptimizerInfo>& RegisteredOptimizers();
const OptimizerInfo& FindOptimizer(std::string_view name);  // throws OptionError listing the names
std::unique_ptr<Optimizer> MakeOptimizer(std::string_view name, const OptionMap& options);

// Shared by every backend: wrap up a run. Takes the Objective's best point, its counts and times,
// verifies the point with the reference integrator (when run.verify), and sets success. The status
// becomes kTargetReached or kBudgetExhausted when the Objective says so, overriding `status`
// unless it is an error status.
Result FinishRun(const Objective& objective, const RunContext& run, Status status, std::string message,
                 int backend_code = 0, std::string backend_reason = "");

// A uniform draw in [0, 1) from raw mt19937_64 bits (standard distributions differ between
// standard libraries; ours must not).
double Uniform01(uint64_t bits);

}  // namespace pendubench
