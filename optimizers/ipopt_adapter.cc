#include "optimizers/ipopt_adapter.h"

#include <coin/IpIpoptApplication.hpp>
#include <coin/IpTNLP.hpp>

#include <algorithm>
#include <cmath>
#include <exception>
#include <mutex>
#include <span>
#include <string>
#include <vector>

#include "optimizers/backends.h"
#include "optimizers/constraint_rank.h"
#include "optimizers/ipopt_common.h"
#include "optimizers/multiple_shooting.h"

namespace pendubench {
namespace {

using Ipopt::Index;
using Ipopt::Number;

Status MapStatus(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded:
    case Ipopt::Solved_To_Acceptable_Level:
    case Ipopt::Feasible_Point_Found: return Status::kConverged;
    case Ipopt::Maximum_Iterations_Exceeded:
    case Ipopt::Maximum_CpuTime_Exceeded:
    case Ipopt::User_Requested_Stop:  // our callback: the run contract says target or budget
      return Status::kBudgetExhausted;
    case Ipopt::Infeasible_Problem_Detected:
    case Ipopt::Restoration_Failed:
    case Ipopt::Search_Direction_Becomes_Too_Small: return Status::kStalled;
    case Ipopt::Diverging_Iterates:
    case Ipopt::Invalid_Number_Detected:
    case Ipopt::Error_In_Step_Computation: return Status::kNumericalFailure;
    default: return Status::kBackendError;
  }
}

// The settings both solvers share, then Initialize. Reads no ipopt.opt file.
template <class Options>
Ipopt::ApplicationReturnStatus Configure(const Options& options, Ipopt::IpoptApplication& app) {
  Ipopt::SmartPtr<Ipopt::OptionsList> o = app.Options();
  o->SetStringValue("sb", "yes");  // no banner
  o->SetIntegerValue("print_level", options.print_level);
  o->SetStringValue("hessian_approximation", "limited-memory");
  o->SetIntegerValue("limited_memory_max_history", options.limited_memory_max_history);
  o->SetStringValue("limited_memory_aug_solver", options.limited_memory_aug_solver);
  o->SetNumericValue("tol", options.tol);
  o->SetNumericValue("constr_viol_tol", options.constr_viol_tol);
  // "Acceptable" must not mean less accurate than asked for.
  o->SetNumericValue("acceptable_tol", options.tol);
  o->SetNumericValue("acceptable_constr_viol_tol", options.constr_viol_tol);
  o->SetIntegerValue("max_iter", options.max_iter);
  o->SetStringValue("mu_strategy", options.mu_strategy);
  o->SetNumericValue("bound_relax_factor", 0.0);  // evaluate only inside the box
  o->SetStringValue("honor_original_bounds", "yes");
  return app.Initialize("");
}

class ShootingNlp final : public Ipopt::TNLP {
 public:
  enum class Goal { kFeasibility, kEffort, kTime };

  // kept: the constraints Ipopt sees (indices into the problem's).
  ShootingNlp(Objective& objective, Goal goal, std::vector<double> start, std::vector<int> kept)
      : objective_(objective),
        goal_(goal),
        start_(std::move(start)),
        box_(objective.bounds()),
        n_(objective.dimension()),
        m_all_(objective.problem().num_constraints()),
        m_(static_cast<int>(kept.size())),
        kept_(std::move(kept)) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& style) override {
    n = n_;
    m = m_;
    nnz_jac_g = n_ * m_;  // dense
    nnz_h_lag = 0;        // limited-memory Hessian
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index, Number* x_l, Number* x_u, Index, Number* g_l, Number* g_u) override {
    for (int j = 0; j < n_; ++j) {
      x_l[j] = box_.lower[j];
      x_u[j] = box_.upper[j];
    }
    for (int i = 0; i < m_; ++i) g_l[i] = g_u[i] = 0.0;  // the terminal equalities
    return true;
  }

  bool get_starting_point(Index, bool init_x, Number* x, bool, Number*, Number*, Index, bool, Number*) override {
    if (init_x) std::copy(start_.begin(), start_.end(), x);
    return true;
  }

  bool eval_f(Index, const Number* x, bool, Number& f) override {
    f = Value(x, nullptr);
    return std::isfinite(f);
  }

  bool eval_grad_f(Index, const Number* x, bool, Number* g) override {
    Value(x, g);
    return true;
  }

  bool eval_g(Index, const Number* x, bool, Index, Number* g) override {
    if (!Have(x, false)) return false;
    for (int k = 0; k < m_; ++k) g[k] = c_[kept_[k]];
    return true;
  }

  bool eval_jac_g(Index, const Number* x, bool, Index, Index, Index* rows, Index* cols, Number* values) override {
    if (values == nullptr) {  // structure: dense, row-major
      for (int i = 0, k = 0; i < m_; ++i)
        for (int j = 0; j < n_; ++j, ++k) {
          rows[k] = i;
          cols[k] = j;
        }
      return true;
    }
    if (!Have(x, true)) return false;
    for (int k = 0; k < m_; ++k)
      std::copy_n(&jac_[static_cast<size_t>(kept_[k]) * n_], n_, values + static_cast<size_t>(k) * n_);
    return true;
  }

  bool intermediate_callback(Ipopt::AlgorithmMode, Index, Number, Number, Number, Number, Number, Number, Number,
                             Number, Index, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    return !Spent();
  }

  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number*, const Number*, Index,
                         const Number*, const Number*, Number, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    final_x_.assign(x, x + n);
  }

  bool refused() const { return refused_; }
  const std::vector<double>& final_x() const { return final_x_; }

 private:
  // Spent budget; for effort and time the target does not count (the solve would stop at the first
  // feasible point instead of optimising).
  bool Spent() const {
    if (goal_ == Goal::kFeasibility) return objective_.Stop();
    const Budget& b = objective_.budget();  // stop_reason() would name the target first
    return objective_.remaining_cost() <= 0 || (b.max_wall_s > 0 && objective_.wall_s() >= b.max_wall_s);
  }

  // Ipopt keeps iterates inside the box (bound_relax_factor 0); clamping guards rounding.
  std::vector<double> Clamp(const Number* x) const {
    std::vector<double> v(x, x + n_);
    for (int j = 0; j < n_; ++j) v[j] = std::clamp(v[j], box_.lower[j], box_.upper[j]);
    return v;
  }

  // Makes c_ (and jac_ when jacobian) current at x, evaluating through the Objective if needed.
  bool Have(const Number* raw, bool jacobian) {
    const std::vector<double> x = Clamp(raw);
    if (x != x_) {
      x_ = x;
      have_c_ = have_jac_ = false;
    }
    if (have_jac_ || (have_c_ && !jacobian)) return ok_;
    if (Spent()) {
      refused_ = true;
      return false;
    }
    c_.assign(m_all_, 0.0);
    if (jacobian) {
      jac_.assign(static_cast<size_t>(m_all_) * n_, 0.0);
      ok_ = objective_.ConstraintJacobian(x_, c_, jac_);
      have_jac_ = true;
    } else {
      ok_ = objective_.Constraints(x_, c_);
    }
    have_c_ = true;
    ok_ = ok_ && std::all_of(c_.begin(), c_.end(), [](double v) { return std::isfinite(v); });
    return ok_;
  }

  // The objective value, and its gradient into grad when non-null: closed forms, no rollout.
  double Value(const Number* x, Number* grad) const {
    if (grad) std::fill(grad, grad + n_, 0.0);
    if (goal_ == Goal::kFeasibility) return 0.0;
    const std::span<const double> theta(x, n_);
    const std::span<double> gradient = grad ? std::span<double>(grad, n_) : std::span<double>();
    return goal_ == Goal::kTime ? objective_.Duration(theta, gradient) : objective_.Effort(theta, gradient);
  }

  Objective& objective_;
  Goal goal_;
  std::vector<double> start_;
  Bounds box_;
  int n_, m_all_, m_;
  std::vector<int> kept_;
  std::vector<double> x_, c_, jac_, final_x_;
  bool have_c_ = false, have_jac_ = false, ok_ = false, refused_ = false;
};

// Ipopt on the multiple-shooting formulation (optimizers/multiple_shooting.h): Ipopt's view of it.
class MultipleShootingNlp final : public Ipopt::TNLP {
 public:
  MultipleShootingNlp(Objective& objective, int segments) : objective_(objective), shooting_(objective, segments) {}

  // The initial guess from theta's single-shooting rollout. False if that rollout fails.
  bool Initialise(const std::vector<double>& theta) { return shooting_.Initialise(theta, &z0_); }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& style) override {
    n = shooting_.variables();
    m = shooting_.equalities();
    nnz_jac_g = shooting_.nonzeros();
    nnz_h_lag = 0;  // limited-memory Hessian
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index, Number* x_l, Number* x_u, Index, Number* g_l, Number* g_u) override {
    const Bounds box = objective_.bounds();
    const int n = shooting_.parameters();
    for (int j = 0; j < shooting_.variables(); ++j) {
      x_l[j] = j < n ? box.lower[j] : -2e19;  // states unbounded (Ipopt: |bound| >= 1e19 is none)
      x_u[j] = j < n ? box.upper[j] : 2e19;
    }
    for (int i = 0; i < shooting_.equalities(); ++i) g_l[i] = g_u[i] = 0.0;
    return true;
  }

  bool get_starting_point(Index, bool init_x, Number* x, bool, Number*, Number*, Index, bool, Number*) override {
    if (init_x) std::copy(z0_.begin(), z0_.end(), x);
    return true;
  }

  bool eval_f(Index, const Number*, bool, Number& f) override {
    f = 0.0;
    return true;
  }

  bool eval_grad_f(Index, const Number*, bool, Number* g) override {
    std::fill(g, g + shooting_.variables(), 0.0);
    return true;
  }

  bool eval_g(Index, const Number* x, bool, Index, Number* g) override {
    if (!Have(x, false)) return false;
    std::copy(shooting_.g().begin(), shooting_.g().end(), g);
    return true;
  }

  bool eval_jac_g(Index, const Number* x, bool, Index, Index, Index* rows, Index* cols, Number* values) override {
    int e = 0;
    if (values == nullptr) {
      shooting_.ForEachEntry(false, [&](int r, int c, double) {
        rows[e] = r;
        cols[e] = c;
        ++e;
      });
      return true;
    }
    if (!Have(x, true)) return false;
    shooting_.ForEachEntry(true, [&](int, int, double v) { values[e++] = v; });
    return true;
  }

  bool intermediate_callback(Ipopt::AlgorithmMode, Index, Number, Number, Number, Number, Number, Number, Number,
                             Number, Index, const Ipopt::IpoptData*, Ipopt::IpoptCalculatedQuantities*) override {
    return !objective_.Stop();
  }

  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number*, const Number*, Index,
                         const Number*, const Number*, Number, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    final_x_.assign(x, x + n);
  }

  bool refused() const { return shooting_.refused(); }
  // theta of the final iterate (or of the last point evaluated, or of the start), inside the box.
  std::vector<double> FinalTheta() const {
    return shooting_.Theta(!final_x_.empty() ? final_x_ : !shooting_.last().empty() ? shooting_.last() : z0_);
  }

 private:
  bool Have(const Number* x, bool jacobian) {
    return shooting_.At({x, static_cast<size_t>(shooting_.variables())}, jacobian);
  }

  Objective& objective_;
  MultipleShooting shooting_;
  std::vector<double> z0_, final_x_;
};

}  // namespace

const OptionFields<IpoptOptions>& IpoptOptions::Fields() {
  static const auto* fields = [] {
    auto* f = new OptionFields<IpoptOptions>;
    f->Add("objective", &IpoptOptions::objective,
           "what to minimise subject to the terminal equalities: zero, control effort, or tf",
           {"feasibility", "effort", "time"})
        .Add("tol", &IpoptOptions::tol, "Ipopt overall convergence tolerance")
        .Add("constr_viol_tol", &IpoptOptions::constr_viol_tol, "max |terminal error| at convergence (rad, rad/s)")
        .Add("max_iter", &IpoptOptions::max_iter, "Ipopt iteration limit (the rollout budget normally stops first)")
        .Add("print_level", &IpoptOptions::print_level, "Ipopt console output level, 0-12 (0: silent)")
        .Add("mu_strategy", &IpoptOptions::mu_strategy, "barrier parameter update (adaptive fails on Case A effort)",
             {"monotone", "adaptive"})
        .Add("rank_tol", &IpoptOptions::rank_tol,
             "drop constraints whose gradients depend on others at the start; 0 keeps all")
        .Add("limited_memory_max_history", &IpoptOptions::limited_memory_max_history,
             "L-BFGS pairs kept for the Hessian approximation")
        .Add("limited_memory_aug_solver", &IpoptOptions::limited_memory_aug_solver,
             "L-BFGS term in the KKT solve: a Sherman-Morrison update (2 x history extra linear solves per "
             "iterate) or an extended system (one factorisation, no extra solves)",
             {"sherman-morrison", "extended"});
    return f;
  }();
  return *fields;
}

void IpoptOptions::Validate() const {
  const std::string who = "ipopt.shooting";
  Require(tol > 0, who, "tol", "must be > 0");
  Require(constr_viol_tol > 0, who, "constr_viol_tol", "must be > 0");
  Require(max_iter >= 0, who, "max_iter", "must be >= 0");
  Require(print_level >= 0 && print_level <= 12, who, "print_level", "must be in 0..12");
  Require(limited_memory_max_history >= 1, who, "limited_memory_max_history", "must be >= 1");
  Require(rank_tol >= 0 && rank_tol < 1, who, "rank_tol", "must be in [0, 1)");
}

IpoptShooting::IpoptShooting(IpoptOptions options) : options_(std::move(options)) { options_.Validate(); }

void IpoptShooting::CheckSetup(const Problem& problem, const Budget&) const {
  Require(problem.num_constraints() > 0, "ipopt.shooting", "objective", "needs a problem with terminal constraints");
  if (options_.objective == "feasibility") return;
  Require(problem.has_effort_and_duration(), "ipopt.shooting", "objective",
          "'" + options_.objective + "' needs a problem with closed-form effort and duration");
  Require(options_.objective != "time" || problem.duration_is_free(), "ipopt.shooting", "objective",
          "'time' needs a free duration (w free)");
}

SearchOutcome IpoptShooting::Search(Objective& objective, const RunContext& run) const {
  const std::vector<double>& start = *run.start;
  const ShootingNlp::Goal goal = options_.objective == "feasibility" ? ShootingNlp::Goal::kFeasibility
                                 : options_.objective == "effort"    ? ShootingNlp::Goal::kEffort
                                                                     : ShootingNlp::Goal::kTime;
  const std::lock_guard<std::mutex> lock(IpoptMutex());  // held for the whole solve (MUMPS)
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = NewIpoptApplication(options_.print_level > 0);
  Ipopt::ApplicationReturnStatus status = Configure(options_, *app);
  if (status != Ipopt::Solve_Succeeded)
    return {Status::kBackendError, "ipopt: initialisation failed", status, IpoptStatusName(status)};

  // An interior-point method needs a full-rank constraint Jacobian (constraint_rank.h).
  std::string note;
  const std::vector<int> kept = KeptConstraints(objective, start, options_.rank_tol, &note);
  Ipopt::SmartPtr<ShootingNlp> nlp = new ShootingNlp(objective, goal, start, kept);
  status = app->OptimizeTNLP(Ipopt::GetRawPtr(nlp));

  SearchOutcome out{MapStatus(status), IpoptStatusName(status), status, IpoptStatusName(status)};
  // Our stop (the callback, or an evaluation refused past the budget, which Ipopt reports as an
  // invalid number): the contract names target or budget; backend_reason keeps Ipopt's word.
  if (nlp->refused()) out.status = Status::kBudgetExhausted;
  if (out.status == Status::kBudgetExhausted) out.message.clear();
  if (!note.empty()) out.message += (out.message.empty() ? "" : "; ") + note;
  // Effort and time, converged: the answer is Ipopt's optimum, not the lowest ft (one rollout gives
  // its fast ft). Otherwise the lowest ft seen, as for every optimizer (an unconverged last iterate
  // is often a restoration-phase point far from feasible).
  if (goal != ShootingNlp::Goal::kFeasibility && !nlp->final_x().empty() && out.status == Status::kConverged) {
    const Bounds box = objective.bounds();
    std::vector<double> x = nlp->final_x();
    for (size_t j = 0; j < x.size(); ++j) x[j] = std::clamp(x[j], box.lower[j], box.upper[j]);
    out.reported_ft = objective.Evaluate(x);
    out.reported_theta = std::move(x);
  }
  return out;
}

const OptionFields<IpoptMultipleShootingOptions>& IpoptMultipleShootingOptions::Fields() {
  using O = IpoptMultipleShootingOptions;
  static const auto* fields = [] {
    auto* f = new OptionFields<O>;
    f->Add("segments", &O::segments, "shooting segments: equal step ranges of the period (1: single shooting)")
        .Add("tol", &O::tol, "Ipopt overall convergence tolerance")
        .Add("constr_viol_tol", &O::constr_viol_tol, "max |continuity or terminal error| at convergence")
        .Add("max_iter", &O::max_iter, "Ipopt iteration limit (the rollout budget normally stops first)")
        .Add("print_level", &O::print_level, "Ipopt console output level, 0-12 (0: silent)")
        .Add("mu_strategy", &O::mu_strategy, "barrier parameter update", {"monotone", "adaptive"})
        .Add("limited_memory_max_history", &O::limited_memory_max_history,
             "L-BFGS pairs kept for the Hessian approximation")
        .Add("limited_memory_aug_solver", &O::limited_memory_aug_solver,
             "L-BFGS term in the KKT solve: a Sherman-Morrison update (2 x history extra linear solves per "
             "iterate) or an extended system (one factorisation, no extra solves)",
             {"sherman-morrison", "extended"});
    return f;
  }();
  return *fields;
}

void IpoptMultipleShootingOptions::Validate() const {
  const std::string who = "ipopt.multiple_shooting";
  Require(segments >= 1 && segments <= 64, who, "segments", "must be in 1..64");
  Require(tol > 0, who, "tol", "must be > 0");
  Require(constr_viol_tol > 0, who, "constr_viol_tol", "must be > 0");
  Require(max_iter >= 0, who, "max_iter", "must be >= 0");
  Require(print_level >= 0 && print_level <= 12, who, "print_level", "must be in 0..12");
  Require(limited_memory_max_history >= 1, who, "limited_memory_max_history", "must be >= 1");
}

IpoptMultipleShooting::IpoptMultipleShooting(IpoptMultipleShootingOptions options) : options_(std::move(options)) {
  options_.Validate();
}

long IpoptMultipleShooting::MaxBatchCost(int dimension) const { return MultipleShooting::MaxOvershoot(dimension); }

void IpoptMultipleShooting::CheckSetup(const Problem& problem, const Budget&) const {
  const ShootingSegments* segments = problem.segments();
  Require(segments != nullptr, "ipopt.multiple_shooting", "segments", "needs a problem that offers shooting segments");
  Require(options_.segments <= segments->steps(), "ipopt.multiple_shooting", "segments",
          "must not exceed the integrator's steps (" + std::to_string(segments->steps()) + ")");
}

SearchOutcome IpoptMultipleShooting::Search(Objective& objective, const RunContext& run) const {
  const std::vector<double>& start = *run.start;
  const std::lock_guard<std::mutex> lock(IpoptMutex());  // held for the whole solve (MUMPS)
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = NewIpoptApplication(options_.print_level > 0);
  Ipopt::ApplicationReturnStatus status = Configure(options_, *app);
  if (status != Ipopt::Solve_Succeeded)
    return {Status::kBackendError, "ipopt: initialisation failed", status, IpoptStatusName(status)};

  Ipopt::SmartPtr<MultipleShootingNlp> nlp = new MultipleShootingNlp(objective, options_.segments);
  if (!nlp->Initialise(start)) {
    objective.Evaluate(start);
    return {Status::kNumericalFailure, "ipopt.multiple_shooting: the rollout of the start failed"};
  }
  status = app->OptimizeTNLP(Ipopt::GetRawPtr(nlp));
  SearchOutcome out{MapStatus(status), IpoptStatusName(status), status, IpoptStatusName(status)};
  if (nlp->refused()) out.status = Status::kBudgetExhausted;
  if (out.status == Status::kBudgetExhausted) out.message.clear();
  // The Objective has seen only near-feasible points: record the final iterate's true point.
  objective.Evaluate(nlp->FinalTheta());
  return out;
}

void RegisterIpopt() {
  OptimizerInfo info;
  info.family = "ipopt";
  info.uses_gradient = true;
  info.uses_constraints = true;
  info.local = true;
  info.serial_only = true;  // MUMPS: one solve at a time per process

  info.name = "ipopt.shooting";
  info.description = "Ipopt, direct single shooting: terminal equalities, L-BFGS Hessian; zero/effort/time objective";
  RegisterWithOptions<IpoptOptions, IpoptShooting>(info);

  info.name = "ipopt.multiple_shooting";
  info.description = "Ipopt, multiple shooting: segment start states as variables, continuity and terminal equalities";
  RegisterWithOptions<IpoptMultipleShootingOptions, IpoptMultipleShooting>(info);
}

}  // namespace pendubench
