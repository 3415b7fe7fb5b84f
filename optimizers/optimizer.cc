#include "optimizers/optimizer.h"

#include <cstdio>
#include <mutex>
#include <sstream>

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
  });
}

}  // namespace

const char* ToString(Status s) {
  switch (s) {
    case Status::kTargetReached: return "target_reached";
    case Status::kConverged: return "converged";
    case Status::kBudgetExhausted: return "budget_exhausted";
    case Status::kStalled: return "stalled";
    case Status::kNumericalFailure: return "numerical_failure";
    case Status::kBackendError: return "backend_error";
    case Status::kInvalidOptions: return "invalid_options";
  }
  return "?";
}

Status StatusFromString(std::string_view s) {
  for (Status t : {Status::kTargetReached, Status::kConverged, Status::kBudgetExhausted, Status::kStalled,
                   Status::kNumericalFailure, Status::kBackendError, Status::kInvalidOptions})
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

Result FinishRun(const Objective& objective, const RunContext& run, Status status, std::string message,
                 int backend_code, std::string backend_reason) {
  Result r;
  r.status = status;
  const bool error = status == Status::kBackendError || status == Status::kInvalidOptions ||
                     status == Status::kNumericalFailure;
  switch (objective.stop_reason()) {
    case StopReason::kTargetReached:
      r.status = Status::kTargetReached;
      break;
    case StopReason::kCostExhausted:
    case StopReason::kWallTimeExhausted:
      if (!error) r.status = Status::kBudgetExhausted;
      break;
    case StopReason::kNone:
      break;
  }
  if (!error && r.status != status && message.empty()) message = ToString(objective.stop_reason());
  r.message = message.empty() ? ToString(r.status) : message;
  r.rollouts = objective.rollouts();
  r.derivative_rollouts = objective.derivative_rollouts();
  r.cost = objective.cost();
  r.wall_s = objective.wall_s();
  r.cpu_s = objective.cpu_s();
  r.backend_code = backend_code;
  r.backend_reason = std::move(backend_reason);
  if (objective.has_best()) {
    r.theta = objective.best_theta();
    r.ft = objective.best_ft();
    if (!objective.steering_problem()) {
      // An analytic test function: no integrator to verify with; success is the target on ft.
      r.verified.ok = true;
      r.verified.integrator = "none";
      r.verified.ft = r.ft;
      r.success = objective.budget().target_ft > 0 && r.ft <= objective.budget().target_ft;
    } else if (run.verify) {
      r.verified = objective.problem().Verify(r.theta);
      r.success = r.verified.ok && r.verified.ft <= objective.problem().problem_case().eps0;
    } else {
      r.verified = objective.problem().Evaluate(r.theta);
    }
  } else {
    r.verified.message = "no point was evaluated";
  }
  return r;
}

std::string Result::BriefReport() const {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "status %s (%s)\nverified ft %.3e (%s)  success %s\nangle errors %.2e %.2e rad  speeds %.2e "
                "%.2e rad/s\ntf %.4f s  peak torque %.3f N m\nrollouts %ld  derivative rollouts %ld  cost %ld  "
                "wall %.3f s",
                ToString(status), message.c_str(), verified.ft, verified.integrator.c_str(), success ? "yes" : "no",
                verified.err_q1, verified.err_q2, verified.x.dq1, verified.x.dq2, verified.tf_s,
                verified.peak_torque_nm, rollouts, derivative_rollouts, cost, wall_s);
  return buf;
}

double Uniform01(uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; }

}  // namespace pendubench
