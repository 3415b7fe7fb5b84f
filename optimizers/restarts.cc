#include "optimizers/restarts.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "optimizers/backends.h"

namespace pendubench {
namespace {

// Splits "role.key=value" entries off for an inner optimizer; the rest stay for the meta's own table.
OptionMap TakePrefixed(OptionMap* values, const std::string& role) {
  OptionMap inner;
  const std::string prefix = role + ".";
  for (auto it = values->begin(); it != values->end();) {
    if (it->first.size() > prefix.size() && it->first.compare(0, prefix.size(), prefix) == 0) {
      inner[it->first.substr(prefix.size())] = it->second;
      it = values->erase(it);
    } else {
      ++it;
    }
  }
  return inner;
}

// Creates the inner optimizer of a role, with errors that say which role and option.
std::unique_ptr<Optimizer> MakeInner(const std::string& who, const std::string& role, const std::string& name,
                                     const OptionMap& options, bool must_be_local) {
  const OptimizerInfo* info = nullptr;
  try {
    info = &FindOptimizer(name);
  } catch (const OptionError& e) {
    throw OptionError(who + ": option '" + role + "': " + e.what());
  }
  Require(info->family != "meta", who, role, "must name a backend, not another meta-optimizer ('" + name + "')");
  if (must_be_local)
    Require(info->local, who, role, "must name a local method (one that starts from a point); '" + name + "' is not");
  try {
    return MakeOptimizer(name, options);
  } catch (const OptionError& e) {
    throw OptionError(who + ": options '" + role + ".*' for " + name + ": " + e.what());
  }
}

std::vector<double> Clamped(std::span<const double> x, const Bounds& box) {
  std::vector<double> out(x.begin(), x.end());
  for (size_t j = 0; j < out.size(); ++j) out[j] = std::clamp(out[j], box.lower[j], box.upper[j]);
  return out;
}

bool HasStoppingBudget(const Budget& b) { return b.max_cost > 0 || b.max_wall_s > 0; }

}  // namespace

// ---------------------------------------------------------------------------------------------
// restarts

const OptionFields<RestartsOptions>& RestartsOptions::Fields() {
  static const auto* fields = [] {
    auto* f = new OptionFields<RestartsOptions>;
    f->Add("local", &RestartsOptions::local, "registered local method to restart (its options: local.KEY=VALUE)")
        .Add("max_restarts", &RestartsOptions::max_restarts, "runs of the local method; 0 = until target or budget");
    return f;
  }();
  return *fields;
}

void RestartsOptions::Validate() const { Require(max_restarts >= 0, "restarts", "max_restarts", "must be >= 0"); }

Restarts::Restarts(RestartsOptions options, const OptionMap& local_options) : options_(std::move(options)) {
  options_.Validate();
  local_ = MakeInner("restarts", "local", options_.local, local_options, true);
}

Result Restarts::Minimize(Objective& objective, const RunContext& run) const {
  const int n = objective.dimension();
  const Bounds box = objective.bounds();
  if (options_.max_restarts == 0 && !HasStoppingBudget(objective.budget()))
    return FinishRun(objective, run, Status::kInvalidOptions,
                     "restarts: give a cost or wall budget, or max_restarts > 0 (nothing else ends the restarts)");
  if (run.start && static_cast<int>(run.start->size()) != n)
    return FinishRun(objective, run, Status::kInvalidOptions, "start has the wrong number of parameters");

  std::mt19937_64 rng(run.seed);
  long runs = 0;
  bool all_failed = true;  // every run ended in a numerical failure
  Result last;
  while (!objective.Stop()) {
    if (options_.max_restarts > 0 && runs >= options_.max_restarts) {
      return FinishRun(objective, run, all_failed ? Status::kNumericalFailure : Status::kStalled,
                       "restart limit: " + std::to_string(runs) + " runs of " + options_.local, static_cast<int>(runs),
                       last.backend_reason);
    }
    RunContext inner;
    inner.seed = rng();
    inner.verify = false;
    std::vector<double> x(n);
    for (int j = 0; j < n; ++j) x[j] = box.lower[j] + Uniform01(rng()) * (box.upper[j] - box.lower[j]);
    inner.start = runs == 0 && run.start ? Clamped(*run.start, box) : x;
    const long cost_before = objective.cost();
    last = local_->Minimize(objective, inner);
    ++runs;
    if (last.status == Status::kInvalidOptions || objective.cost() == cost_before)
      return FinishRun(objective, run, last.status == Status::kInvalidOptions ? last.status : Status::kBackendError,
                       options_.local + " made no evaluation: " + last.message, static_cast<int>(runs),
                       last.backend_reason);
    all_failed = all_failed && last.status == Status::kNumericalFailure;
  }
  return FinishRun(objective, run, all_failed ? Status::kNumericalFailure : Status::kBudgetExhausted,
                   std::to_string(runs) + " runs of " + options_.local + (all_failed ? ", all failed numerically" : ""),
                   static_cast<int>(runs), last.backend_reason);
}

// ---------------------------------------------------------------------------------------------
// hybrid

const OptionFields<HybridOptions>& HybridOptions::Fields() {
  static const auto* fields = [] {
    auto* f = new OptionFields<HybridOptions>;
    f->Add("global", &HybridOptions::global, "registered method of the first phase (its options: global.KEY=VALUE)")
        .Add("local", &HybridOptions::local, "registered local method polishing the best point (local.KEY=VALUE)")
        .Add("global_share", &HybridOptions::global_share, "share of the cost budget for the global phase, in (0, 1)");
    return f;
  }();
  return *fields;
}

void HybridOptions::Validate() const {
  Require(global_share > 0 && global_share < 1, "hybrid", "global_share", "must be in (0, 1)");
}

Hybrid::Hybrid(HybridOptions options, const OptionMap& global_options, const OptionMap& local_options)
    : options_(std::move(options)) {
  options_.Validate();
  global_ = MakeInner("hybrid", "global", options_.global, global_options, false);
  local_ = MakeInner("hybrid", "local", options_.local, local_options, true);
}

long Hybrid::MaxBatchCost(int dimension) const {
  return std::max(global_->MaxBatchCost(dimension), local_->MaxBatchCost(dimension));
}

Result Hybrid::Minimize(Objective& objective, const RunContext& run) const {
  const int n = objective.dimension();
  const Bounds box = objective.bounds();
  if (objective.budget().max_cost <= 0)
    return FinishRun(objective, run, Status::kInvalidOptions, "hybrid: needs a cost budget to share between its phases");
  if (run.start && static_cast<int>(run.start->size()) != n)
    return FinishRun(objective, run, Status::kInvalidOptions, "start has the wrong number of parameters");

  std::mt19937_64 rng(run.seed);
  RunContext global_run;
  global_run.seed = rng();
  global_run.verify = false;
  RunContext local_run;
  local_run.seed = rng();
  local_run.verify = false;

  if (run.start) objective.Evaluate(Clamped(*run.start, box));  // the polish starts here unless beaten
  const long share = std::llround(options_.global_share * static_cast<double>(objective.remaining_cost()));
  objective.set_phase_cost_limit(std::max(1L, objective.cost() + share));
  const Result global = global_->Minimize(objective, global_run);
  objective.set_phase_cost_limit(0);
  std::string message = options_.global + ": " + global.message;
  if (global.status == Status::kInvalidOptions || global.status == Status::kBackendError)
    return FinishRun(objective, run, global.status, message, global.backend_code, global.backend_reason);
  if (objective.Stop()) return FinishRun(objective, run, global.status, message, global.backend_code, global.backend_reason);

  if (objective.has_best()) local_run.start = objective.best_theta();  // else the local method's default
  const Result local = local_->Minimize(objective, local_run);
  message += "; " + options_.local + ": " + local.message;
  return FinishRun(objective, run, local.status, message, local.backend_code, local.backend_reason);
}

void RegisterMeta() {
  {
    OptimizerInfo info;
    info.name = "restarts";
    info.description = "independent restarts of a local method from seeded uniform points (first: --start)";
    info.family = "meta";
    info.uses_gradient = true;  // with the default local method, ceres.lm
    info.local = true;
    info.options = RestartsOptions::Fields().Describe(RestartsOptions{});
    RegisterOptimizer(info, [](const OptionMap& values) {
      OptionMap own = values;
      const OptionMap local = TakePrefixed(&own, "local");
      RestartsOptions o;
      RestartsOptions::Fields().Apply("restarts", own, &o);
      return std::make_unique<Restarts>(o, local);
    });
  }
  {
    OptimizerInfo info;
    info.name = "hybrid";
    info.description = "a global method on a share of the budget, then a local method polishing its best point";
    info.family = "meta";
    info.uses_gradient = true;  // with the default local method, ceres.lm
    info.options = HybridOptions::Fields().Describe(HybridOptions{});
    RegisterOptimizer(info, [](const OptionMap& values) {
      OptionMap own = values;
      const OptionMap global = TakePrefixed(&own, "global");
      const OptionMap local = TakePrefixed(&own, "local");
      HybridOptions o;
      HybridOptions::Fields().Apply("hybrid", own, &o);
      return std::make_unique<Hybrid>(o, global, local);
    });
  }
}

}  // namespace pendubench
