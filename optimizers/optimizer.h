// The one optimizer interface. Optimizer::Run owns the run contract; a backend implements only its
// search, evaluates only through the Objective, and is created by name from the registry.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "core/objective.h"
#include "core/problem.h"
#include "core/random.h"
#include "optimizers/options.h"

namespace pendubench {

enum class Status {
  kTargetReached,     // best ft (fast integrator) <= eps0, and the reference confirmed that point
  kConverged,         // the method's own convergence test fired at a point that is a verified solution
  kLocalMinimum,      // ... fired at a point that is not a solution (the message gives its verified ft)
  kBudgetExhausted,   // rollout cost or wall time spent
  kStalled,           // no progress for the method's patience, or its generation or restart limit
  kNumericalFailure,  // non-finite values stopped the method
  kBackendError,      // the library reported an error or threw (the message has its text)
};
const char* ToString(Status s);
// Parses the names ToString gives; throws std::invalid_argument otherwise.
Status StatusFromString(std::string_view s);

// What a run is given besides the Objective (which carries the problem and the budget).
struct RunContext {
  uint64_t seed = 1;                         // every random draw of the run derives from this
  std::optional<std::vector<double>> start;  // for methods that take one; none: DrawUniformStart(seed)
  bool verify = true;                        // re-simulate the best point with the reference integrator
};

// What a backend's search hands back to the run contract (Optimizer::Run), which adds the counts,
// the times and the verification.
struct SearchOutcome {
  SearchOutcome() = default;
  SearchOutcome(Status s, std::string why = "", int code = 0, std::string reason = "")
      : status(s), message(std::move(why)), backend_code(code), backend_reason(std::move(reason)) {}

  Status status = Status::kBudgetExhausted;  // the Objective's stop reason overrides this (see CompleteRun)
  std::string message;                       // where the search ended, in its own words
  int backend_code = 0;                      // the library's own return code, where it has one
  std::string backend_reason;                // ... and its name
  // The point the backend answers with when it is not the Objective's best (Ipopt's effort or time
  // optimum), with its fast ft as evaluated through the Objective.
  std::optional<std::vector<double>> reported_theta;
  double reported_ft = 0;
};

struct Result {
  Status status = Status::kBackendError;
  std::string message;                   // human-readable stop reason
  std::vector<double> theta;             // best point found (free parameters); empty if none
  double ft = Problem::kFailureFitness;  // best ft by the fast integrator
  TerminalReport verified;               // the reference integrator's report of theta
  bool success = false;                  // verified.ok and both reference figures (ft, ft_check) <= eps0
  bool marginal = false;                 // the two reference figures straddle eps0: neither success nor failure
  long rollouts = 0, derivative_rollouts = 0, cost = 0;
  double wall_s = 0, cpu_s = 0;
  int backend_code = 0;        // the library's own return code, where it has one
  std::string backend_reason;  // ... and its name
  // The reference polish (core/polish.h): whether it was on, the Gauss-Newton steps it took (at
  // target checks and at the end) and their cost in base rollouts (part of `cost`).
  bool polish = false;
  int polish_steps = 0;
  long polish_cost = 0;

  // One paragraph: status, verified ft, terminal errors, tf, counts, time.
  std::string BriefReport() const;
};

class Optimizer {
 public:
  virtual ~Optimizer() = default;

  // The run contract, the same for every backend: checks the set-up (CheckSetup) and the start
  // (ValidateStart) before any evaluation, throwing std::invalid_argument; gives a method that takes
  // a start the seeded uniform point when none is given; runs the search; turns an exception from it
  // into kBackendError with its text; and verifies the answer once (CompleteRun).
  Result Run(Objective& objective, const RunContext& run) const;

  // Throws OptionError when this optimizer cannot take the problem or the budget (a formulation the
  // problem lacks, a budget a meta-optimizer cannot share): a set-up error, never a run status.
  virtual void CheckSetup(const Problem& problem, const Budget& budget) const {}
  // True for methods that start from one point (RunContext::start); the others sample the box and
  // refuse a start.
  virtual bool takes_start() const { return false; }
  // The most cost the method spends between two looks at objective.Stop(): a population, or one
  // Jacobian (n + 1). A run may overshoot its budget by at most this much.
  virtual long MaxBatchCost(int dimension) const { return dimension + 1; }
  // The reference polish's default for this method when the budget leaves it unset (Budget::polish).
  virtual bool polishes() const { return false; }

 private:
  // The backend's search: evaluates only through the Objective, polls objective.Stop().
  virtual SearchOutcome Search(Objective& objective, const RunContext& run) const = 0;
};

// Throws std::invalid_argument unless start has the problem's dimension and every value is finite
// and inside its bounds ("start: A1 = 50 lies outside its bounds [-10, 10]"). One rule for all
// backends: a start outside the box is refused, never clamped.
void ValidateStart(const Problem& problem, std::span<const double> start);

// What the registry knows about an optimizer.
struct OptimizerInfo {
  std::string name;         // "pso", "pagmo.cmaes", "nlopt.ln_bobyqa", "ceres.lm", ...
  std::string description;  // one line
  std::string family;       // "paper", "pagmo", "nlopt", "ceres", "ipopt", "meta"
  bool needs_bounds = true;
  bool uses_gradient = false;
  bool uses_constraints = false;
  bool local = false;        // takes a start (RunContext::start, else the seeded uniform point)
  bool serial_only = false;  // never two runs at once in one process (Ipopt's MUMPS is not thread-safe)
  // No seed enters the search (a deterministic division of the box, a low-discrepancy sequence):
  // every run of an instance is the same run, so a suite runs it once per instance and summaries
  // count that one run, never its copies. The conformance suite checks the flag both ways.
  bool seed_independent = false;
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

// The end of every run: the Objective's best point (or the search's reported point), its counts and
// times, the verification by the reference integrator (when run.verify) and success. The status
// becomes kTargetReached or kBudgetExhausted when the Objective says so (error statuses stay), and
// kConverged becomes kLocalMinimum unless the point is a solution. Optimizer::Run calls it; so may
// code that runs a search outside the registry (the Python module).
// With the polish on (Objective::polish) a verified point that misses eps0 is polished first
// (core/polish.h), its cost charged to the run.
Result CompleteRun(Objective& objective, const RunContext& run, SearchOutcome outcome);

// Clamps each entry of theta into [lower, upper] (NaN entries are left as they are); true if any
// moved. CompleteRun applies it to the reported point, so no reported theta lies outside the box.
bool ProjectOntoBox(const Bounds& box, std::vector<double>* theta);

}  // namespace pendubench
