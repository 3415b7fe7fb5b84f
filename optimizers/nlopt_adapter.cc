#include "optimizers/nlopt_adapter.h"

#include "optimizers/constraint_rank.h"

#include <algorithm>
#include <climits>
#include <cmath>
#include <memory>
#include <nlopt.hpp>
#include <span>
#include <vector>

#include "optimizers/backends.h"

namespace pendubench {
namespace {

constexpr double kFailure = Problem::kFailureFitness;

// The subsolvers MLSL and AUGLAG may use (their options' spellings).
struct LocalChoice {
  const char* name;
  nlopt::algorithm algorithm;
};
constexpr LocalChoice kLocalChoices[] = {
    {"ln_bobyqa", nlopt::LN_BOBYQA}, {"ln_sbplx", nlopt::LN_SBPLX},
    {"ln_cobyla", nlopt::LN_COBYLA}, {"ln_neldermead", nlopt::LN_NELDERMEAD},
    {"ld_lbfgs", nlopt::LD_LBFGS},   {"ld_slsqp", nlopt::LD_SLSQP},
    {"ld_mma", nlopt::LD_MMA},
};

std::vector<std::string> LocalNames() {
  std::vector<std::string> names;
  for (const LocalChoice& c : kLocalChoices) names.push_back(c.name);
  return names;
}

const LocalChoice* FindLocal(const std::string& name) {
  for (const LocalChoice& c : kLocalChoices)
    if (name == c.name) return &c;
  return nullptr;
}

bool NeedsLocal(int algorithm) { return algorithm == nlopt::G_MLSL_LDS || algorithm == nlopt::AUGLAG_EQ; }

bool IsGradient(int algorithm) {
  return algorithm == nlopt::LD_SLSQP || algorithm == nlopt::LD_MMA || algorithm == nlopt::LD_LBFGS;
}

// Which option fields an algorithm registers.
enum FieldSet : unsigned {
  kTolerances = 1,  // xtol_rel, ftol_rel
  kStep = 2,        // initial_step
  kPopulation = 4,  // population
  kLocal = 8,       // local_algorithm, local_xtol_rel, local_ftol_rel, local_maxeval
  kEquality = 16,   // constraint_tol, objective, rank_tol
};

struct Spec {
  const char* name;
  nlopt::algorithm algorithm;
  NloptForm form;
  bool local;
  unsigned fields;
  const char* default_local;  // "" when the algorithm has no subsolver
  const char* description;
};

constexpr Spec kSpecs[] = {
    {"nlopt.gn_direct_l", nlopt::GN_DIRECT_L, NloptForm::kBox, false, kTolerances, "",
     "NLopt DIRECT-L: deterministic division of the box, locally biased"},
    {"nlopt.gn_crs2_lm", nlopt::GN_CRS2_LM, NloptForm::kBox, false, kTolerances | kPopulation, "",
     "NLopt CRS2 with local mutation: controlled random search"},
    {"nlopt.gn_isres", nlopt::GN_ISRES, NloptForm::kBox, false, kTolerances | kPopulation, "",
     "NLopt ISRES: improved stochastic ranking evolution strategy"},
    {"nlopt.gn_esch", nlopt::GN_ESCH, NloptForm::kBox, false, kTolerances | kPopulation, "",
     "NLopt ESCH: evolutionary algorithm"},
    {"nlopt.g_mlsl_lds", nlopt::G_MLSL_LDS, NloptForm::kBox, false, kTolerances | kStep | kPopulation | kLocal,
     "ln_bobyqa", "NLopt MLSL on a Sobol sequence: multi-level single-linkage starts of a local subsolver"},
    {"nlopt.ln_bobyqa", nlopt::LN_BOBYQA, NloptForm::kBox, true, kTolerances | kStep, "",
     "NLopt BOBYQA: bound-constrained quadratic-model trust region, derivative-free"},
    {"nlopt.ln_sbplx", nlopt::LN_SBPLX, NloptForm::kBox, true, kTolerances | kStep, "",
     "NLopt Sbplx: Nelder-Mead on subspaces (Subplex), derivative-free"},
    {"nlopt.ln_cobyla", nlopt::LN_COBYLA, NloptForm::kBox, true, kTolerances | kStep, "",
     "NLopt COBYLA: linear-model trust region, derivative-free"},
    {"nlopt.ln_neldermead", nlopt::LN_NELDERMEAD, NloptForm::kBox, true, kTolerances | kStep, "",
     "NLopt Nelder-Mead simplex with bounds"},
    {"nlopt.ld_slsqp", nlopt::LD_SLSQP, NloptForm::kBox, true, kTolerances, "",
     "NLopt SLSQP on the exact gradient 2 J^T r"},
    {"nlopt.ld_mma", nlopt::LD_MMA, NloptForm::kBox, true, kTolerances, "",
     "NLopt MMA (method of moving asymptotes) on the exact gradient 2 J^T r"},
    {"nlopt.ld_lbfgs", nlopt::LD_LBFGS, NloptForm::kBox, true, kTolerances, "",
     "NLopt L-BFGS with bounds on the exact gradient 2 J^T r"},
    {"nlopt.gn_isres.eq", nlopt::GN_ISRES, NloptForm::kEquality, false, kTolerances | kPopulation | kEquality, "",
     "NLopt ISRES, min ft subject to the terminal equalities c(theta) = 0"},
    {"nlopt.ln_cobyla.eq", nlopt::LN_COBYLA, NloptForm::kEquality, true, kTolerances | kStep | kEquality, "",
     "NLopt COBYLA, min ft subject to the terminal equalities c(theta) = 0, derivative-free"},
    {"nlopt.ld_slsqp.eq", nlopt::LD_SLSQP, NloptForm::kEquality, true, kTolerances | kEquality, "",
     "NLopt SLSQP, min ft subject to c(theta) = 0, exact gradients of ft and c"},
    {"nlopt.auglag.eq", nlopt::AUGLAG_EQ, NloptForm::kEquality, true, kTolerances | kStep | kLocal | kEquality,
     "ld_lbfgs", "NLopt augmented Lagrangian for c(theta) = 0 around a local subsolver, min ft"},
};

NloptOptions DefaultsFor(const Spec& spec) {
  NloptOptions o;
  // Globals: tolerances off so the budget governs. Locals: a tight step test ends a converged run.
  o.xtol_rel = spec.local ? 1e-12 : 0;
  o.local_algorithm = spec.default_local;
  // SQP needs independent constraint gradients; the Pendubot's four terminal conditions have rank 3.
  if (spec.algorithm == nlopt::LD_SLSQP && spec.form == NloptForm::kEquality) o.rank_tol = 1e-6;
  return o;
}

OptionFields<NloptOptions> FieldsFor(const Spec& spec) {
  OptionFields<NloptOptions> f;
  if (spec.fields & kTolerances)
    f.Add("xtol_rel", &NloptOptions::xtol_rel, "stop on a relative step in theta below this; 0 = off")
        .Add("ftol_rel", &NloptOptions::ftol_rel, "stop on a relative change of ft below this; 0 = off");
  if (spec.fields & kStep)
    f.Add("initial_step", &NloptOptions::initial_step,
          "first step as a fraction of each box width, in [0, 1]; 0 = NLopt's heuristic");
  if (spec.fields & kPopulation)
    f.Add("population", &NloptOptions::population,
          spec.algorithm == nlopt::G_MLSL_LDS ? "sample points per MLSL iteration; 0 = NLopt's default"
                                              : "population size; 0 = NLopt's default");
  if (spec.fields & kLocal)
    f.Add("local_algorithm", &NloptOptions::local_algorithm, "the local subsolver", LocalNames())
        .Add("local_xtol_rel", &NloptOptions::local_xtol_rel, "the subsolver's xtol_rel; 0 = off")
        .Add("local_ftol_rel", &NloptOptions::local_ftol_rel, "the subsolver's ftol_rel; 0 = off")
        .Add("local_maxeval", &NloptOptions::local_maxeval, "evaluations per subsolver run; 0 = budget only");
  if (spec.fields & kEquality)
    f.Add("constraint_tol", &NloptOptions::constraint_tol, "feasibility tolerance per terminal condition c_i")
        .Add("objective", &NloptOptions::objective,
             "what is minimised subject to c = 0: ft, or zero (feasibility only, half the rollouts)",
             {"fitness", "zero"})
        .Add("rank_tol", &NloptOptions::rank_tol,
             "drop constraints dependent at the start to this relative tolerance (one Jacobian); 0 = keep all");
  return f;
}

// The state the callbacks share for one solve.
struct Session {
  Objective* objective;
  nlopt::opt* opt;  // the outer optimizer: its force_stop() is passed on to MLSL's subsolver
  bool zero_objective;
  std::vector<int> kept;  // the constraints NLopt sees (indices into the problem's)
  bool forced = false;    // a callback force-stopped NLopt because the Objective said Stop()
  std::vector<double> r, jacobian, c, constraint_jacobian;
};

bool AllFinite(std::span<const double> v) {
  return std::all_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

// ft, and on request its gradient 2 J^T r. A failed evaluation gives the (finite) failure value
// and a zero gradient: NLopt misbehaves on NaN.
double ObjectiveCallback(unsigned n, const double* x, double* grad, void* data) {
  Session& s = *static_cast<Session*>(data);
  if (grad) std::fill(grad, grad + n, 0.0);
  if (s.zero_objective) return 0.0;
  if (s.objective->Stop()) {
    s.forced = true;
    s.opt->force_stop();
    return kFailure;
  }
  const std::span<const double> theta(x, n);
  if (!grad) {
    const double ft = s.objective->Evaluate(theta);
    return std::isfinite(ft) ? std::min(ft, kFailure) : kFailure;
  }
  if (!s.objective->Jacobian(theta, s.r, s.jacobian) || !AllFinite(s.r) || !AllFinite(s.jacobian)) return kFailure;
  double ft = 0;
  for (double ri : s.r) ft += ri * ri;
  if (!(ft < kFailure)) return kFailure;
  for (size_t i = 0; i < s.r.size(); ++i)
    for (unsigned j = 0; j < n; ++j) grad[j] += 2 * s.jacobian[i * n + j] * s.r[i];
  return ft;
}

// c(theta) and on request dc/dtheta (row-major m x n, NLopt's layout too).
void ConstraintCallback(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data) {
  Session& s = *static_cast<Session*>(data);
  auto fail = [&] {
    std::fill(result, result + m, kFailure);
    if (grad) std::fill(grad, grad + static_cast<size_t>(m) * n, 0.0);
  };
  if (s.objective->Stop()) {
    s.forced = true;
    s.opt->force_stop();
    return fail();
  }
  const std::span<const double> theta(x, n);
  const bool ok =
      grad ? s.objective->ConstraintJacobian(theta, s.c, s.constraint_jacobian) : s.objective->Constraints(theta, s.c);
  if (!ok || !AllFinite(s.c) || (grad && !AllFinite(s.constraint_jacobian))) return fail();
  for (unsigned k = 0; k < m; ++k) {
    const int i = s.kept[k];
    result[k] = s.c[i];
    if (grad) std::copy_n(&s.constraint_jacobian[static_cast<size_t>(i) * n], n, grad + static_cast<size_t>(k) * n);
  }
}

// NLopt's return codes that are not thrown.
Status StatusOf(nlopt::result code, std::string* message) {
  switch (code) {
    case nlopt::STOPVAL_REACHED: *message = "NLopt: ft reached the target (stopval)"; return Status::kTargetReached;
    case nlopt::FTOL_REACHED: *message = "NLopt: relative change of ft below ftol_rel"; return Status::kConverged;
    case nlopt::XTOL_REACHED: *message = "NLopt: relative step below xtol_rel"; return Status::kConverged;
    case nlopt::MAXEVAL_REACHED:
      *message = "NLopt: evaluation limit (the remaining budget) reached";
      return Status::kBudgetExhausted;
    case nlopt::MAXTIME_REACHED: *message = "NLopt: time limit reached"; return Status::kBudgetExhausted;
    case nlopt::SUCCESS: *message = "NLopt: success"; return Status::kConverged;
    default:
      *message = std::string("NLopt returned ") + nlopt_result_to_string(static_cast<nlopt_result>(code));
      return Status::kBackendError;
  }
}

}  // namespace

void NloptOptions::Validate(const std::string& who) const {
  Require(xtol_rel >= 0, who, "xtol_rel", "must be >= 0");
  Require(ftol_rel >= 0, who, "ftol_rel", "must be >= 0");
  Require(initial_step >= 0 && initial_step <= 1, who, "initial_step", "must be in [0, 1]");
  Require(population == 0 || population >= 2, who, "population", "must be 0 (NLopt's default) or >= 2");
  Require(population <= kMaxPopulation, who, "population", "must be <= " + std::to_string(kMaxPopulation));
  Require(local_algorithm.empty() || FindLocal(local_algorithm), who, "local_algorithm",
          "must be one of ln_bobyqa, ln_sbplx, ln_cobyla, ln_neldermead, ld_lbfgs, ld_slsqp, ld_mma");
  Require(local_xtol_rel >= 0, who, "local_xtol_rel", "must be >= 0");
  Require(local_ftol_rel >= 0, who, "local_ftol_rel", "must be >= 0");
  Require(local_maxeval >= 0 && local_maxeval <= INT_MAX, who, "local_maxeval", "must be in [0, 2^31)");
  Require(constraint_tol > 0, who, "constraint_tol", "must be > 0");
  Require(objective == "fitness" || objective == "zero", who, "objective", "must be fitness or zero");
  Require(rank_tol >= 0 && rank_tol < 1, who, "rank_tol", "must be in [0, 1)");
}

NloptOptimizer::NloptOptimizer(std::string name, int algorithm, NloptForm form, bool local, NloptOptions options)
    : name_(std::move(name)), algorithm_(algorithm), form_(form), local_(local), options_(std::move(options)) {
  options_.Validate(name_);
  Require(!NeedsLocal(algorithm_) || !options_.local_algorithm.empty(), name_, "local_algorithm",
          "is required for this method");
}

void NloptOptimizer::CheckSetup(const Problem& problem, const Budget&) const {
  const int n = problem.num_parameters();
  if (algorithm_ == nlopt::GN_CRS2_LM && options_.population > 0)
    Require(options_.population >= n + 1, name_, "population",
            "must be >= n + 1 = " + std::to_string(n + 1) + " for CRS2");
}

namespace {

// NLopt's evaluation limit from the remaining cost: the least rollout cost of one NLopt evaluation.
// L-BFGS and MMA always take the gradient; SLSQP's line search and MLSL's global samples do not,
// so those count 1 (objective) plus 1 (constraints), and force_stop ends the run when the
// Objective's budget is spent.
int MaxEvaluations(const Objective& objective, int algorithm, bool equality, bool zero_objective) {
  long per_evaluation = 1;
  if (algorithm == nlopt::LD_LBFGS || algorithm == nlopt::LD_MMA)
    per_evaluation = objective.derivative_weight();
  else if (equality && !zero_objective)
    per_evaluation = 2;
  const long remaining = objective.remaining_rollouts();
  return remaining == LONG_MAX ? 0 : static_cast<int>(std::clamp(remaining / per_evaluation, 1L, long{INT_MAX}));
}

// Bounds, tolerances, limits, the subsolver and the callbacks on opt; throws NLopt's errors.
void Configure(nlopt::opt& opt, const NloptOptions& o, const LocalChoice* sub, const Objective& objective,
               bool equality, int maxeval, Session* session) {
  const Bounds box = objective.bounds();
  const int n = objective.dimension();
  opt.set_lower_bounds(box.lower);
  opt.set_upper_bounds(box.upper);
  opt.set_xtol_rel(o.xtol_rel);
  opt.set_ftol_rel(o.ftol_rel);
  opt.set_maxeval(maxeval);
  // stopval is on NLopt's objective, ft only in the box form; a confirmed target (the default) is the
  // Objective's to decide, and the callbacks force-stop NLopt once it has.
  const Budget& budget = objective.budget();
  if (!equality && budget.target_ft > 0 && !budget.confirm_target) opt.set_stopval(budget.target_ft);
  if (o.population > 0) opt.set_population(o.population);
  if (o.initial_step > 0) {
    std::vector<double> dx(n);
    for (int j = 0; j < n; ++j) dx[j] = o.initial_step * (box.upper[j] - box.lower[j]);
    opt.set_initial_step(dx);
  }
  if (sub) {
    nlopt::opt local(sub->algorithm, n);
    local.set_xtol_rel(o.local_xtol_rel);
    local.set_ftol_rel(o.local_ftol_rel);
    local.set_maxeval(static_cast<int>(o.local_maxeval));
    opt.set_local_optimizer(local);
  }
  session->opt = &opt;
  opt.set_min_objective(ObjectiveCallback, session);
  if (equality)
    opt.add_equality_mconstraint(ConstraintCallback, session,
                                 std::vector<double>(session->kept.size(), o.constraint_tol));
}

// How a solve ended: NLopt's code and our status and message for it.
struct Ending {
  nlopt::result code = nlopt::FAILURE;
  Status status = Status::kBackendError;
  std::string message;
};

// Runs opt from x and maps every way NLopt can end (return codes and exceptions) to a status.
Ending Optimize(nlopt::opt& opt, std::vector<double>& x, const Session& session, const Objective& objective) {
  Ending e;
  double f = kFailure;
  try {
    e.code = opt.optimize(x, f);
    e.status = StatusOf(e.code, &e.message);
  } catch (const nlopt::roundoff_limited&) {
    e = {nlopt::ROUNDOFF_LIMITED, Status::kStalled, "NLopt: roundoff limited further progress"};
  } catch (const nlopt::forced_stop&) {
    // Our callbacks force the stop only when the Objective says so; the run contract names the reason.
    e.code = nlopt::FORCED_STOP;
    e.status = objective.Stop() ? Status::kBudgetExhausted : Status::kBackendError;
    e.message = objective.Stop() ? ToString(objective.stop_reason()) : "NLopt: forced stop";
  } catch (const std::invalid_argument& ex) {
    e = {nlopt::INVALID_ARGS, Status::kBackendError, std::string("NLopt: invalid argument: ") + ex.what()};
  } catch (const std::bad_alloc&) {
    e = {nlopt::OUT_OF_MEMORY, Status::kBackendError, "NLopt: out of memory"};
  } catch (const std::exception& ex) {
    e = {opt.last_optimize_result(), Status::kBackendError, std::string("NLopt: ") + ex.what()};
  }
  // Once force-stopped, a subsolver may end with FAILURE rather than FORCED_STOP (seen with
  // AUGLAG around L-BFGS), and AUGLAG passes that on. The stop was ours: say so.
  if (session.forced && e.code != nlopt::FORCED_STOP && objective.Stop() && e.status == Status::kBackendError) {
    e.status = Status::kBudgetExhausted;
    e.message = std::string(ToString(objective.stop_reason())) + " (NLopt then returned " +
                nlopt_result_to_string(static_cast<nlopt_result>(e.code)) + ")";
  }
  if (objective.has_best() && objective.best_ft() >= kFailure && e.status != Status::kBackendError) {
    e.status = Status::kNumericalFailure;
    e.message = "every evaluation failed";
  }
  return e;
}

}  // namespace

SearchOutcome NloptOptimizer::Search(Objective& objective, const RunContext& run) const {
  const int n = objective.dimension();
  const Bounds box = objective.bounds();
  const bool equality = form_ == NloptForm::kEquality;
  const int m = equality ? objective.problem().num_constraints() : 0;

  // Local methods start from the run's start; globals sample the box and always get the midpoint
  // as NLopt's x, so no start can favour them.
  std::vector<double> x(n);
  for (int j = 0; j < n; ++j) x[j] = 0.5 * (box.lower[j] + box.upper[j]);
  if (local_) x = *run.start;
  if (objective.Stop()) return {Status::kBudgetExhausted, "budget spent before the start"};

  const LocalChoice* sub = NeedsLocal(algorithm_) ? FindLocal(options_.local_algorithm) : nullptr;
  const bool zero_objective = equality && options_.objective == "zero";
  Session session{&objective, nullptr, zero_objective, {}, false, {}, {}, {}, {}};
  session.r.resize(objective.problem().num_residuals());
  session.jacobian.resize(session.r.size() * n);
  session.c.resize(m);
  session.constraint_jacobian.resize(static_cast<size_t>(m) * n);

  std::string dropped, note;
  if (equality) {
    session.kept = KeptConstraints(objective, x, options_.rank_tol, &note);
    for (int i = 0, k = 0; i < m; ++i) {
      if (k < static_cast<int>(session.kept.size()) && session.kept[k] == i)
        ++k;
      else
        dropped += (dropped.empty() ? "" : ", ") + std::to_string(i);
    }
    if (objective.Stop()) return {Status::kBudgetExhausted, "budget spent by the constraint-rank check"};
  }

  nlopt::opt opt;
  try {
    opt = nlopt::opt(static_cast<nlopt::algorithm>(algorithm_), n);
    Configure(opt, options_, sub, objective, equality, MaxEvaluations(objective, algorithm_, equality, zero_objective),
              &session);
  } catch (const std::exception& e) {
    return {Status::kBackendError, name_ + ": NLopt setup failed: " + e.what(), nlopt::FAILURE, "FAILURE"};
  }
  // Thread-local in NLopt 2.7 (see the header): seeding here, on the solving thread, suffices.
  nlopt::srand(static_cast<unsigned long>(run.seed));
  Ending e = Optimize(opt, x, session, objective);
  if (!dropped.empty())
    e.message += (e.message.empty() ? "" : "; ") + std::string("dependent constraints dropped: ") + dropped;
  if (!note.empty()) e.message += "; " + note;
  return {e.status, e.message, static_cast<int>(e.code), nlopt_result_to_string(static_cast<nlopt_result>(e.code))};
}

void RegisterNlopt() {
  for (const Spec& spec : kSpecs) {
    auto fields = std::make_shared<const OptionFields<NloptOptions>>(FieldsFor(spec));
    const NloptOptions defaults = DefaultsFor(spec);
    OptimizerInfo info;
    info.name = spec.name;
    info.description = spec.description;
    info.family = "nlopt";
    info.uses_gradient = IsGradient(spec.algorithm) || (spec.default_local[0] == 'l' && spec.default_local[1] == 'd');
    info.uses_constraints = spec.form == NloptForm::kEquality;
    info.local = spec.local;
    // DIRECT-L divides the box deterministically; MLSL-LDS draws its starts from NLopt's Sobol
    // sequence and runs a deterministic local subsolver from each. Neither reads nlopt_srand.
    info.seed_independent = spec.algorithm == nlopt::GN_DIRECT_L || spec.algorithm == nlopt::G_MLSL_LDS;
    info.options = fields->Describe(defaults);
    RegisterOptimizer(info, [spec, fields, defaults](const OptionMap& values) {
      NloptOptions o = defaults;
      fields->Apply(spec.name, values, &o);
      return std::make_unique<NloptOptimizer>(spec.name, spec.algorithm, spec.form, spec.local, o);
    });
  }
}

}  // namespace pendubench
