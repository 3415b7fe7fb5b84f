#include "optimizers/restarts.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "optimizers/backends.h"
#include "optimizers/inner.h"

namespace pendubench {
namespace {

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

void Restarts::CheckSetup(const Problem& problem, const Budget& budget) const {
  Require(options_.max_restarts > 0 || HasStoppingBudget(budget), "restarts", "max_restarts",
          "must be > 0 without a cost or wall budget (nothing else ends the restarts)");
  local_->CheckSetup(problem, budget);
}

SearchOutcome Restarts::Search(Objective& objective, const RunContext& run) const {
  const Bounds box = objective.bounds();
  std::mt19937_64 rng(run.seed);
  long runs = 0;
  bool all_failed = true;  // every run ended in a numerical failure
  Result last;
  while (!objective.Stop()) {
    if (options_.max_restarts > 0 && runs >= options_.max_restarts)
      return {all_failed ? Status::kNumericalFailure : Status::kStalled,
              "restart limit: " + std::to_string(runs) + " runs of " + options_.local, static_cast<int>(runs),
              last.backend_reason};
    RunContext inner;
    inner.seed = rng();
    inner.verify = false;
    inner.start = UniformPoint(rng, box);
    const long cost_before = objective.cost();
    last = local_->Run(objective, inner);
    ++runs;
    if (objective.cost() == cost_before)
      return {Status::kBackendError, options_.local + " made no evaluation: " + last.message, static_cast<int>(runs),
              last.backend_reason};
    all_failed = all_failed && last.status == Status::kNumericalFailure;
  }
  return {all_failed ? Status::kNumericalFailure : Status::kBudgetExhausted,
          std::to_string(runs) + " runs of " + options_.local + (all_failed ? ", all failed numerically" : ""),
          static_cast<int>(runs), last.backend_reason};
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

void Hybrid::CheckSetup(const Problem& problem, const Budget& budget) const {
  Require(budget.max_cost > 0, "hybrid", "global_share", "needs a cost budget to share between its phases");
  global_->CheckSetup(problem, budget);
  local_->CheckSetup(problem, budget);
}

SearchOutcome Hybrid::Search(Objective& objective, const RunContext& run) const {
  const Bounds box = objective.bounds();
  std::mt19937_64 rng(run.seed);
  RunContext global_run;
  global_run.seed = rng();
  global_run.verify = false;
  RunContext local_run;
  local_run.seed = rng();
  local_run.verify = false;

  const long share = std::llround(options_.global_share * static_cast<double>(objective.remaining_cost()));
  objective.set_phase_cost_limit(std::max(1L, objective.cost() + share));
  const Result global = global_->Run(objective, global_run);
  objective.set_phase_cost_limit(0);
  std::string message = options_.global + ": " + global.message;
  if (global.status == Status::kBackendError || objective.Stop())
    return {global.status, message, global.backend_code, global.backend_reason};

  if (objective.has_best()) local_run.start = objective.best_theta();  // else the local method's seeded start
  Result local = local_->Run(objective, local_run);
  message += "; " + options_.local + ": " + local.message;
  // The rest of the budget: the local method again from seeded uniform points.
  long restarts = 0;
  while (!objective.Stop() && local.status != Status::kBackendError) {
    RunContext again;
    again.seed = rng();
    again.verify = false;
    again.start = UniformPoint(rng, box);
    const long cost_before = objective.cost();
    local = local_->Run(objective, again);
    ++restarts;
    if (objective.cost() == cost_before) break;  // nothing more to spend it on
  }
  if (restarts > 0) message += "; then " + std::to_string(restarts) + " restarts of " + options_.local;
  return {local.status, message, local.backend_code, local.backend_reason};
}

void RegisterMeta() {
  {
    OptimizerInfo info;
    info.name = "restarts";
    info.description = "independent restarts of a local method from seeded uniform points";
    info.family = "meta";
    info.uses_gradient = true;  // with the default local method, ceres.lm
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
    info.description =
        "a global method on a share of the budget, a local method polishing its best point, then restarts";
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
