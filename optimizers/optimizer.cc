#include "optimizers/optimizer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include "core/format.h"
#include "core/polish.h"

#include "optimizers/backends.h"

namespace pendubench {
namespace {

struct Entry {
  OptimizerInfo info;
  OptimizerFactory factory;
};

std::vector<Entry>& Entries() {
  static std::vector<Entry> entries;
  return entries;
}

std::vector<OptimizerInfo>& Infos() {
  static std::vector<OptimizerInfo> infos;
  return infos;
}

void EnsureBuiltins() {
  static std::once_flag once;
  std::call_once(once, [] {
    RegisterPaperPso();
    RegisterPagmo();
    RegisterCeres();
    RegisterIpopt();
    RegisterMeta();
    RegisterNlopt();
    RegisterPortfolio();
  });
}

}  // namespace

const char* ToString(Status s) {
  switch (s) {
    case Status::kTargetReached: return "target_reached";
    case Status::kConverged: return "converged";
    case Status::kLocalMinimum: return "local_minimum";
    case Status::kBudgetExhausted: return "budget_exhausted";
    case Status::kStalled: return "stalled";
    case Status::kNumericalFailure: return "numerical_failure";
    case Status::kBackendError: return "backend_error";
  }
  return "?";
}

Status StatusFromString(std::string_view s) {
  for (Status t : {Status::kTargetReached, Status::kConverged, Status::kLocalMinimum, Status::kBudgetExhausted,
                   Status::kStalled, Status::kNumericalFailure, Status::kBackendError})
    if (s == ToString(t)) return t;
  throw std::invalid_argument("unknown status '" + std::string(s) + "'");
}

void RegisterOptimizer(OptimizerInfo info, OptimizerFactory factory) {
  for (const Entry& e : Entries())
    if (e.info.name == info.name) throw std::logic_error("optimizer registered twice: " + info.name);
  Infos().push_back(info);
  Entries().push_back({std::move(info), std::move(factory)});
}

const std::vector<OptimizerInfo>& RegisteredOptimizers() {
  EnsureBuiltins();
  return Infos();
}

const OptimizerInfo& FindOptimizer(std::string_view name) {
  EnsureBuiltins();
  for (const Entry& e : Entries())
    if (e.info.name == name) return e.info;
  std::string names;
  for (const Entry& e : Entries()) names += (names.empty() ? "" : ", ") + e.info.name;
  throw OptionError("unknown optimizer '" + std::string(name) + "'; registered: " + names);
}

std::unique_ptr<Optimizer> MakeOptimizer(std::string_view name, const OptionMap& options) {
  FindOptimizer(name);
  for (const Entry& e : Entries())
    if (e.info.name == name) return e.factory(options);
  return nullptr;
}

void ValidateStart(const Problem& problem, std::span<const double> start) {
  const int n = problem.num_parameters();
  if (static_cast<int>(start.size()) != n)
    throw std::invalid_argument("start: " + std::to_string(start.size()) + " values given, the problem has " +
                                std::to_string(n) + " free parameters (" + Join(problem.parameter_names(), ", ") + ")");
  const Bounds box = problem.bounds();
  const std::vector<std::string> names = problem.parameter_names();
  for (int j = 0; j < n; ++j)
    if (!(start[j] >= box.lower[j] && start[j] <= box.upper[j]))
      throw std::invalid_argument("start: " + names[j] + " = " + FormatNumber(start[j]) + " lies outside its bounds [" +
                                  FormatNumber(box.lower[j]) + ", " + FormatNumber(box.upper[j]) + "]");
}

Result Optimizer::Run(Objective& objective, const RunContext& run) const {
  CheckSetup(objective.problem(), objective.budget());
  if (!objective.budget().polish) objective.set_polish(polishes());
  RunContext context = run;
  if (takes_start()) {
    if (context.start)
      ValidateStart(objective.problem(), *context.start);
    else
      context.start = DrawUniformStart(context.seed, objective.bounds());
  } else if (context.start) {
    throw std::invalid_argument("start: this method samples the box and takes no start");
  }
  SearchOutcome outcome;
  try {
    outcome = Search(objective, context);
  } catch (const std::exception& e) {
    outcome = {Status::kBackendError, std::string("the backend threw: ") + e.what()};
  } catch (...) {
    outcome = {Status::kBackendError, "the backend threw an unknown exception"};
  }
  return CompleteRun(objective, context, std::move(outcome));
}

bool ProjectOntoBox(const Bounds& box, std::vector<double>* theta) {
  bool moved = false;
  for (size_t j = 0; j < theta->size() && j < box.lower.size(); ++j) {
    double& v = (*theta)[j];
    const double clamped = std::min(std::max(v, box.lower[j]), box.upper[j]);
    if (clamped != v && !std::isnan(v)) {
      v = clamped;
      moved = true;
    }
  }
  return moved;
}

Result CompleteRun(Objective& objective, const RunContext& run, SearchOutcome outcome) {
  Result r;
  r.status = outcome.status;
  std::string message = std::move(outcome.message);
  const bool error = r.status == Status::kBackendError || r.status == Status::kNumericalFailure;
  switch (objective.stop_reason()) {
    case StopReason::kTargetReached: r.status = Status::kTargetReached; break;
    case StopReason::kCostExhausted:
    case StopReason::kWallTimeExhausted:
      if (!error) r.status = Status::kBudgetExhausted;
      break;
    case StopReason::kNone: break;
  }
  if (!error && r.status != outcome.status && message.empty()) message = ToString(objective.stop_reason());
  r.backend_code = outcome.backend_code;
  r.backend_reason = std::move(outcome.backend_reason);
  const Problem& problem = objective.problem();
  const TerminalReport* polished = nullptr;
  if (objective.polished_theta() && !outcome.reported_theta) {
    // A target check's polish verified this point: it is the run's answer.
    r.theta = *objective.polished_theta();
    r.ft = problem.Fitness(r.theta);
    polished = &objective.polished_report();
  } else if (outcome.reported_theta) {
    r.theta = std::move(*outcome.reported_theta);
    r.ft = outcome.reported_ft;
    // The target stop was on another point: the reported one keeps the search's own status.
    if (r.status == Status::kTargetReached && !(r.ft <= objective.budget().target_ft)) r.status = outcome.status;
  } else if (objective.has_best()) {
    r.theta = objective.best_theta();
    r.ft = objective.best_ft();
  }
  if (!r.theta.empty()) {
    // A reported point lies inside the box: a backend that stepped outside by rounding (a phase one
    // ulp above 2 pi) has its point projected onto the box, and the fast ft re-taken there, before
    // anything is verified or reported. Like the verification, that evaluation belongs to the run
    // contract's report, not to the search's cost.
    if (ProjectOntoBox(problem.bounds(), &r.theta)) {
      r.ft = problem.Fitness(r.theta);
      if (r.status == Status::kTargetReached && !(r.ft <= objective.budget().target_ft)) r.status = outcome.status;
    }
    if (run.verify) {
      const TerminalReport* checked = polished ? polished : objective.checked_report(r.theta);
      r.verified = checked ? *checked : problem.Verify(r.theta);
      if (objective.polish() && Judge(r.verified, problem.eps0()) != Verdict::kSuccess) {
        const PolishOutcome p = PolishOnReference(objective, r.theta, r.verified);
        objective.RecordPolish(p);
        if (p.steps > 0) {
          r.theta = p.theta;
          r.verified = p.report;
          r.ft = problem.Fitness(r.theta);
        }
      }
      // Both reference settings must agree; where they straddle eps0 the run is marginal.
      const Verdict verdict = Judge(r.verified, problem.eps0());
      r.success = verdict == Verdict::kSuccess;
      r.marginal = verdict == Verdict::kMarginal;
    } else {
      r.verified = problem.Evaluate(r.theta);
    }
  } else {
    r.verified.message = "no point was evaluated";
  }
  r.rollouts = objective.rollouts();
  r.derivative_rollouts = objective.derivative_rollouts();
  r.cost = objective.cost();
  r.wall_s = objective.wall_s();
  r.cpu_s = objective.cpu_s();
  r.polish = objective.polish();
  r.polish_steps = objective.polish_steps();
  r.polish_cost = objective.polish_cost();
  // A convergence test that fired away from a solution is a local minimum, and says how far it is.
  const bool solved = run.verify ? r.success : r.ft <= problem.eps0();
  if (r.status == Status::kConverged && !solved) {
    r.status = Status::kLocalMinimum;
    message = "stopped at a point that is not a solution: " + std::string(run.verify ? "verified " : "") + "ft " +
              FormatNumber(run.verify ? r.verified.ft : r.ft) + " > eps0 " + FormatNumber(problem.eps0()) +
              (message.empty() ? "" : " (" + message + ")");
  }
  r.message = message.empty() ? ToString(r.status) : message;
  return r;
}

namespace {
// Joint j's entry of a per-joint report vector; NaN for a report without joints (a test problem).
double At(const std::vector<double>& v, size_t j) { return j < v.size() ? v[j] : std::nan(""); }
}  // namespace

std::string Result::BriefReport() const {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "status %s (%s)\nverified ft %.3e (%s)  success %s\nangle errors %.2e %.2e rad  speeds %.2e "
                "%.2e rad/s\ntf %.4f s  peak torque %.3f N m\nrollouts %ld  derivative rollouts %ld  cost %ld  "
                "wall %.3f s",
                ToString(status), message.c_str(), verified.ft, verified.integrator.c_str(), success ? "yes" : "no",
                At(verified.err_q, 0), At(verified.err_q, 1), At(verified.dq, 0), At(verified.dq, 1), verified.tf_s,
                verified.peak_torque_nm, rollouts, derivative_rollouts, cost, wall_s);
  return buf;
}

}  // namespace pendubench
