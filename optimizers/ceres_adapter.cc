#include "optimizers/ceres_adapter.h"

#include <ceres/ceres.h>
#include <glog/logging.h>

#include <algorithm>
#include <exception>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "optimizers/backends.h"
#include "optimizers/multiple_shooting.h"

namespace pendubench {
namespace {

// The residual vector through the Objective (runtime sizes, so not a SizedCostFunction). Residuals
// only when Ceres asks for no Jacobian (trial steps), the derivative rollout otherwise. Returning
// false makes Ceres treat the step as invalid; once the budget is spent nothing is evaluated.
class ObjectiveCost final : public ceres::CostFunction {
 public:
  explicit ObjectiveCost(Objective& objective) : objective_(objective) {
    set_num_residuals(objective.problem().num_residuals());
    mutable_parameter_block_sizes()->push_back(objective.dimension());
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    if (objective_.Stop()) {
      refused_ = true;
      return false;
    }
    const int n = objective_.dimension(), m = num_residuals();
    const std::span<const double> theta(parameters[0], n);
    const std::span<double> r(residuals, m);
    if (jacobians == nullptr || jacobians[0] == nullptr) return objective_.Residuals(theta, r);
    return objective_.Jacobian(theta, r, std::span<double>(jacobians[0], static_cast<size_t>(m) * n));
  }

  bool refused() const { return refused_; }

 private:
  Objective& objective_;
  mutable bool refused_ = false;  // Ceres calls Evaluate through a const pointer
};

// The multiple-shooting equalities g(z) as Ceres' residuals (one parameter block: z). The formulation
// refuses to evaluate once the Objective has stopped.
class ShootingCost final : public ceres::CostFunction {
 public:
  explicit ShootingCost(MultipleShooting& shooting) : shooting_(shooting) {
    set_num_residuals(shooting.equalities());
    mutable_parameter_block_sizes()->push_back(shooting.variables());
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const bool jacobian = jacobians != nullptr && jacobians[0] != nullptr;
    if (!shooting_.At(std::span<const double>(parameters[0], shooting_.variables()), jacobian)) return false;
    std::copy(shooting_.g().begin(), shooting_.g().end(), residuals);
    if (jacobian)
      shooting_.DenseJacobian(
          std::span<double>(jacobians[0], static_cast<size_t>(shooting_.equalities()) * shooting_.variables()));
    return true;
  }

 private:
  MultipleShooting& shooting_;
};

// Ends the solve at the first iteration boundary after the budget is spent or the target reached.
class StopCallback final : public ceres::IterationCallback {
 public:
  explicit StopCallback(const Objective& objective) : objective_(objective) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    return objective_.Stop() ? ceres::SOLVER_TERMINATE_SUCCESSFULLY : ceres::SOLVER_CONTINUE;
  }

 private:
  const Objective& objective_;
};

std::string Name(CeresOptimizer::Strategy s, CeresOptimizer::Form form) {
  return std::string(s == CeresOptimizer::Strategy::kLevenbergMarquardt ? "ceres.lm" : "ceres.dogleg") +
         (form == CeresOptimizer::Form::kMultipleShooting ? ".multiple_shooting" : "");
}

}  // namespace

const OptionFields<CeresOptions>& CeresOptions::Fields(bool multiple_shooting) {
  static const auto make = [](bool shooting) {
    auto* f = new OptionFields<CeresOptions>;
    if (shooting)
      f->Add("segments", &CeresOptions::segments,
             "shooting segments: equal step ranges of the period (1: single shooting)");
    f->Add("max_num_iterations", &CeresOptions::max_num_iterations,
           "Ceres iteration limit (the rollout budget normally stops first)")
        .Add("function_tolerance", &CeresOptions::function_tolerance, "relative cost change that counts as converged")
        .Add("gradient_tolerance", &CeresOptions::gradient_tolerance,
             "projected-gradient max-norm that counts as converged")
        .Add("parameter_tolerance", &CeresOptions::parameter_tolerance, "relative step size that counts as converged")
        .Add("initial_trust_region_radius", &CeresOptions::initial_trust_region_radius,
             "starting trust-region radius (LM: inverse of the initial damping)")
        .Add("linear_solver", &CeresOptions::linear_solver, "dense solver for the step",
             {"dense_qr", "dense_normal_cholesky"});
    return f;
  };
  static const auto* single = make(false);
  static const auto* shooting = make(true);
  return *(multiple_shooting ? shooting : single);
}

void CeresOptions::Validate(const std::string& who) const {
  Require(max_num_iterations >= 1, who, "max_num_iterations", "must be >= 1");
  Require(function_tolerance >= 0, who, "function_tolerance", "must be >= 0");
  Require(gradient_tolerance >= 0, who, "gradient_tolerance", "must be >= 0");
  Require(parameter_tolerance >= 0, who, "parameter_tolerance", "must be >= 0");
  Require(initial_trust_region_radius > 0, who, "initial_trust_region_radius", "must be > 0");
  Require(segments >= 1 && segments <= 64, who, "segments", "must be in 1..64");
}

CeresOptimizer::CeresOptimizer(Strategy strategy, Form form, CeresOptions options)
    : strategy_(strategy), form_(form), options_(std::move(options)) {
  options_.Validate(Name(strategy_, form_));
}

void CeresOptimizer::CheckSetup(const Problem& problem, const Budget&) const {
  if (form_ != Form::kMultipleShooting) return;
  const std::string who = Name(strategy_, form_);
  const ShootingSegments* segments = problem.segments();
  Require(segments != nullptr, who, "segments", "needs a problem that offers shooting segments");
  Require(options_.segments <= segments->steps(), who, "segments",
          "must not exceed the integrator's steps (" + std::to_string(segments->steps()) + ")");
}

long CeresOptimizer::MaxBatchCost(int dimension) const {
  // One Jacobian past the budget (n + 1; the multiple-shooting form adds its start states' extra Jet
  // components and the final iterate's evaluation).
  return form_ == Form::kMultipleShooting ? MultipleShooting::MaxOvershoot(dimension) : dimension + 1;
}

SearchOutcome CeresOptimizer::Search(Objective& objective, const RunContext& run) const {
  const int n = objective.dimension();
  const Bounds box = objective.bounds();
  const std::string who = Name(strategy_, form_);
  std::vector<double> x = *run.start;  // inside the box (the run contract checks it)

  ceres::Problem::Options problem_options;
  problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(problem_options);
  ObjectiveCost cost(objective);
  std::unique_ptr<MultipleShooting> shooting;
  std::unique_ptr<ShootingCost> shooting_cost;
  if (form_ == Form::kMultipleShooting) {
    shooting = std::make_unique<MultipleShooting>(objective, options_.segments);
    std::vector<double> z;
    if (!shooting->Initialise(*run.start, &z)) {
      objective.Evaluate(*run.start);
      return {Status::kNumericalFailure, who + ": the rollout of the start failed"};
    }
    x = std::move(z);
    shooting_cost = std::make_unique<ShootingCost>(*shooting);
    problem.AddResidualBlock(shooting_cost.get(), nullptr, x.data());
  } else {
    problem.AddResidualBlock(&cost, nullptr, x.data());
  }
  for (int j = 0; j < n; ++j) {
    if (shooting && shooting->wraps(j)) continue;  // a phase: free, wrapped at every evaluation
    problem.SetParameterLowerBound(x.data(), j, box.lower[j]);
    problem.SetParameterUpperBound(x.data(), j, box.upper[j]);
  }

  ceres::Solver::Options o;
  o.minimizer_type = ceres::TRUST_REGION;
  o.trust_region_strategy_type =
      strategy_ == Strategy::kLevenbergMarquardt ? ceres::LEVENBERG_MARQUARDT : ceres::DOGLEG;
  o.linear_solver_type = options_.linear_solver == "dense_qr" ? ceres::DENSE_QR : ceres::DENSE_NORMAL_CHOLESKY;
  o.max_num_iterations = options_.max_num_iterations;
  o.function_tolerance = options_.function_tolerance;
  o.gradient_tolerance = options_.gradient_tolerance;
  o.parameter_tolerance = options_.parameter_tolerance;
  o.initial_trust_region_radius = options_.initial_trust_region_radius;
  o.max_solver_time_in_seconds = 1e9;  // the Objective's wall budget governs
  o.num_threads = 1;                   // determinism; populations are not what Ceres parallelises
  o.minimizer_progress_to_stdout = false;
  o.logging_type = ceres::SILENT;
  StopCallback callback(objective);
  o.callbacks.push_back(&callback);
  std::string error;
  if (!o.IsValid(&error)) throw OptionError(who + ": " + error);

  ceres::Solver::Summary summary;
  ceres::Solve(o, &problem, &summary);
  // The Objective has seen only near-feasible points of the multiple-shooting form: record the
  // final iterate's true point.
  const bool refused = cost.refused() || (shooting && shooting->refused());
  if (shooting) objective.Evaluate(shooting->Theta(x));

  const int code = static_cast<int>(summary.termination_type);
  std::string reason = ceres::TerminationTypeToString(summary.termination_type);
  if (!summary.message.empty()) reason += ": " + summary.message;
  Status status;
  std::string message;
  if (refused || summary.termination_type == ceres::USER_SUCCESS || summary.termination_type == ceres::USER_FAILURE) {
    status = Status::kBudgetExhausted;  // the run contract says target or budget
  } else {
    switch (summary.termination_type) {
      case ceres::CONVERGENCE:
        status = Status::kConverged;
        message = summary.message;
        break;
      case ceres::NO_CONVERGENCE:
        status = Status::kStalled;
        message = "iteration limit: " + summary.message;
        break;
      default:
        status = Status::kNumericalFailure;
        message = summary.message;
        break;
    }
  }
  return {status, message, code, reason};
}

void RegisterCeres() {
  // Ceres logs a failed evaluation at ERROR level through glog whatever logging_type says; a failed
  // run is a Status in our Result, so keep glog to fatal messages (registration runs once, before
  // any solve).
  FLAGS_minloglevel = std::max(FLAGS_minloglevel, static_cast<int>(google::GLOG_FATAL));
  using S = CeresOptimizer::Strategy;
  using F = CeresOptimizer::Form;
  const struct {
    S strategy;
    F form;
    const char* description;
  } variants[] = {
      {S::kLevenbergMarquardt, F::kSingleShooting,
       "Ceres Levenberg-Marquardt on r (|r|^2 = ft) with the exact Jacobian"},
      {S::kDogleg, F::kSingleShooting, "Ceres dogleg trust region on r (|r|^2 = ft) with the exact Jacobian"},
      {S::kLevenbergMarquardt, F::kMultipleShooting,
       "Ceres Levenberg-Marquardt on the multiple-shooting equalities (continuity and terminal), dense"},
  };
  for (const auto& v : variants) {
    OptimizerInfo info;
    info.name = Name(v.strategy, v.form);
    info.description = v.description;
    info.family = "ceres";
    info.uses_gradient = true;
    info.local = true;
    const bool shooting = v.form == F::kMultipleShooting;
    info.options = CeresOptions::Fields(shooting).Describe(CeresOptions{});
    RegisterOptimizer(info, [v, shooting](const OptionMap& values) {
      CeresOptions o;
      CeresOptions::Fields(shooting).Apply(Name(v.strategy, v.form), values, &o);
      return std::make_unique<CeresOptimizer>(v.strategy, v.form, o);
    });
  }
}

}  // namespace pendubench
