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

#include "core/problem.h"
#include "optimizers/backends.h"
#include "optimizers/constraint_rank.h"

namespace pendubench {
namespace {

using Ipopt::Index;
using Ipopt::Number;

// MUMPS keeps global state: one Ipopt solve at a time in this process.
std::mutex& IpoptMutex() {
  static std::mutex m;
  return m;
}

const char* StatusName(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates: return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop: return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found: return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed: return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom: return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition: return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option: return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected: return "Invalid_Number_Detected";
    case Ipopt::Unrecoverable_Exception: return "Unrecoverable_Exception";
    case Ipopt::NonIpopt_Exception_Thrown: return "NonIpopt_Exception_Thrown";
    case Ipopt::Insufficient_Memory: return "Insufficient_Memory";
    case Ipopt::Internal_Error: return "Internal_Error";
  }
  return "unknown";
}

Status MapStatus(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded:
    case Ipopt::Solved_To_Acceptable_Level:
    case Ipopt::Feasible_Point_Found:
      return Status::kConverged;
    case Ipopt::Maximum_Iterations_Exceeded:
    case Ipopt::Maximum_CpuTime_Exceeded:
    case Ipopt::User_Requested_Stop:  // our callback: FinishRun says target or budget
      return Status::kBudgetExhausted;
    case Ipopt::Infeasible_Problem_Detected:
    case Ipopt::Restoration_Failed:
    case Ipopt::Search_Direction_Becomes_Too_Small:
      return Status::kStalled;
    case Ipopt::Diverging_Iterates:
    case Ipopt::Invalid_Number_Detected:
    case Ipopt::Error_In_Step_Computation:
      return Status::kNumericalFailure;
    default:
      return Status::kBackendError;
  }
}

// Where w and each A_i sit in theta (-1: fixed by the layout), for the closed-form objectives.
struct HarmonicIndex {
  int w = -1;
  double w_fixed = 0;
  std::vector<int> a;         // per harmonic
  std::vector<double> a_fixed;
};

HarmonicIndex IndexOf(const ControllerLayout& layout) {
  HarmonicIndex h;
  const auto& p = layout.parameters();
  const int d = layout.harmonics();
  int k = 0;
  std::vector<int> slot(p.size(), -1);
  for (size_t j = 0; j < p.size(); ++j)
    if (p[j].free) slot[j] = k++;
  h.w = slot[0];
  h.w_fixed = p[0].value;
  for (int i = 0; i < d; ++i) {
    h.a.push_back(slot[1 + i]);
    h.a_fixed.push_back(p[1 + i].value);
  }
  return h;
}

// The settings both solvers share, then Initialize. Reads no ipopt.opt file.
template <class Options>
Ipopt::ApplicationReturnStatus Configure(const Options& options, Ipopt::IpoptApplication& app) {
  Ipopt::SmartPtr<Ipopt::OptionsList> o = app.Options();
  o->SetStringValue("sb", "yes");  // no banner
  o->SetIntegerValue("print_level", options.print_level);
  o->SetStringValue("hessian_approximation", "limited-memory");
  o->SetIntegerValue("limited_memory_max_history", options.limited_memory_max_history);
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

// RunContext::start (or the box midpoint), clamped into the box.
std::vector<double> StartPoint(const RunContext& run, const Bounds& box) {
  const size_t n = box.lower.size();
  std::vector<double> start(n);
  for (size_t j = 0; j < n; ++j)
    start[j] = std::clamp(run.start ? (*run.start)[j] : 0.5 * (box.lower[j] + box.upper[j]), box.lower[j],
                          box.upper[j]);
  return start;
}

class ShootingNlp final : public Ipopt::TNLP {
 public:
  enum class Goal { kFeasibility, kEffort, kTime };

  // kept: the constraints Ipopt sees (indices into the problem's).
  ShootingNlp(Objective& objective, Goal goal, const HarmonicIndex& index, std::vector<double> start,
              std::vector<int> kept)
      : objective_(objective), goal_(goal), index_(index), start_(std::move(start)), box_(objective.bounds()),
        n_(objective.dimension()), m_all_(objective.problem().num_constraints()), m_(static_cast<int>(kept.size())),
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

  // The objective value, and its gradient into grad when non-null.
  double Value(const Number* x, Number* grad) const {
    if (grad) std::fill(grad, grad + n_, 0.0);
    if (goal_ == Goal::kFeasibility) return 0.0;
    const double w = index_.w >= 0 ? x[index_.w] : index_.w_fixed;
    if (goal_ == Goal::kTime) {
      if (grad) grad[index_.w] = -2 * M_PI / (w * w);
      return 2 * M_PI / w;
    }
    // Effort: integral of u^2 over one period = (tf / 2) sum A_i^2 = (pi / w) sum A_i^2.
    double sum_a2 = 0;
    for (size_t i = 0; i < index_.a.size(); ++i) {
      const double a = index_.a[i] >= 0 ? x[index_.a[i]] : index_.a_fixed[i];
      sum_a2 += a * a;
      if (grad && index_.a[i] >= 0) grad[index_.a[i]] = 2 * M_PI * a / w;
    }
    if (grad && index_.w >= 0) grad[index_.w] = -M_PI * sum_a2 / (w * w);
    return M_PI * sum_a2 / w;
  }

  Objective& objective_;
  Goal goal_;
  HarmonicIndex index_;
  std::vector<double> start_;
  Bounds box_;
  int n_, m_all_, m_;
  std::vector<int> kept_;
  std::vector<double> x_, c_, jac_, final_x_;
  bool have_c_ = false, have_jac_ = false, ok_ = false, refused_ = false;
};

// Multiple shooting (see ipopt_adapter.h). z = (theta, s_1, ..., s_{K-1}).
class MultipleShootingNlp final : public Ipopt::TNLP {
 public:
  static constexpr double kFeasibleCheck = 1e-6;  // max |g| below which the true point is evaluated

  MultipleShootingNlp(Objective& objective, const SteeringProblem& problem, int segments)
      : objective_(objective), problem_(problem), box_(objective.bounds()), n_(objective.dimension()),
        k_(segments), nz_(n_ + 4 * (segments - 1)) {
    for (int k = 0; k <= k_; ++k) begin_.push_back(static_cast<int>(static_cast<long>(problem.steps()) * k / k_));
    const Case& c = problem.problem_case();
    target_ = {c.target.q1, c.target.q2, 0.0, 0.0};
    // L(tf) = L(0) for every theta: with L(0) = 0, q2'(tf) = 0 implies q1'(tf) = 0 (constraint_rank.h).
    terminal_rows_ = std::abs(problem.model().AngularMomentum(c.start)) <= 1e-12 ? std::vector<int>{0, 1, 3}
                                                                                 : std::vector<int>{0, 1, 2, 3};
    m_ = 4 * (k_ - 1) + static_cast<int>(terminal_rows_.size());
    nnz_ = 0;
    ForEachEntry([&](int, int, int) { ++nnz_; });
  }

  // The initial guess: theta, and the states at the segment boundaries of its single-shooting
  // rollout (charged as one rollout). False if that rollout fails.
  bool Initialise(const std::vector<double>& theta) {
    z0_ = theta;
    State<double> x = problem_.problem_case().start;
    bool ok = true;
    for (int k = 0; k + 1 < k_ && ok; ++k) {
      ok = problem_.SegmentEnd(theta, x, begin_[k], begin_[k + 1], &x);
      z0_.insert(z0_.end(), {x.q1, x.q2, x.dq1, x.dq2});
    }
    objective_.Charge(1, 0);
    return ok;
  }

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& style) override {
    n = nz_;
    m = m_;
    nnz_jac_g = nnz_;
    nnz_h_lag = 0;  // limited-memory Hessian
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index, Number* x_l, Number* x_u, Index, Number* g_l, Number* g_u) override {
    for (int j = 0; j < nz_; ++j) {
      x_l[j] = j < n_ ? box_.lower[j] : -2e19;  // states unbounded (Ipopt: |bound| >= 1e19 is none)
      x_u[j] = j < n_ ? box_.upper[j] : 2e19;
    }
    for (int i = 0; i < m_; ++i) g_l[i] = g_u[i] = 0.0;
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
    std::fill(g, g + nz_, 0.0);
    return true;
  }

  bool eval_g(Index, const Number* x, bool, Index, Number* g) override {
    if (!Have(x, false)) return false;
    std::copy(g_.begin(), g_.end(), g);
    return true;
  }

  bool eval_jac_g(Index, const Number* x, bool, Index, Index, Index* rows, Index* cols, Number* values) override {
    if (values == nullptr) {
      int e = 0;
      ForEachEntry([&](int r, int c, int) {
        rows[e] = r;
        cols[e] = c;
        ++e;
      });
      return true;
    }
    if (!Have(x, true)) return false;
    int e = 0;
    ForEachEntry([&](int, int, int idx) { values[e++] = idx >= 0 ? jac_[idx] : -1.0; });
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

  bool refused() const { return refused_; }
  // theta of the final iterate (or of the last point evaluated, or of the start), inside the box.
  std::vector<double> FinalTheta() const {
    const std::vector<double>& z = !final_x_.empty() ? final_x_ : !z_.empty() ? z_ : z0_;
    std::vector<double> theta(z.begin(), z.begin() + n_);
    for (int j = 0; j < n_; ++j) theta[j] = std::clamp(theta[j], box_.lower[j], box_.upper[j]);
    return theta;
  }

 private:
  // The Jacobian's nonzeros in one fixed order: f(row, column, index into jac_ or -1 for the -I
  // entry of the next segment's start). Segment k's rows: its continuity rows (k < K-1) or the
  // terminal rows; columns: theta, its start state (k >= 1), the next start (k < K-1).
  template <typename F>
  void ForEachEntry(F&& f) const {
    const int w = n_ + 4;
    for (int k = 0; k < k_; ++k) {
      const bool last = k + 1 == k_;
      const int count = last ? static_cast<int>(terminal_rows_.size()) : 4;
      for (int t = 0; t < count; ++t) {
        const int i = last ? terminal_rows_[t] : t;  // state component
        const int row = 4 * k + t;
        const int base = (k * 4 + i) * w;
        for (int j = 0; j < n_; ++j) f(row, j, base + j);
        if (k >= 1)
          for (int c = 0; c < 4; ++c) f(row, n_ + 4 * (k - 1) + c, base + n_ + c);
        if (!last) f(row, n_ + 4 * k + i, -1);
      }
    }
  }

  static State<double> StateAt(const std::vector<double>& z, int offset) {
    return {z[offset], z[offset + 1], z[offset + 2], z[offset + 3]};
  }

  // Makes g_ (and jac_ when jacobian) current at raw, charging the Objective if evaluated.
  bool Have(const Number* raw, bool jacobian) {
    std::vector<double> z(raw, raw + nz_);
    for (int j = 0; j < n_; ++j) z[j] = std::clamp(z[j], box_.lower[j], box_.upper[j]);  // guards rounding
    if (z != z_) {
      z_ = std::move(z);
      have_g_ = have_jac_ = checked_ = false;
    }
    if (have_jac_ || (have_g_ && !jacobian)) return ok_;
    if (objective_.Stop()) {
      refused_ = true;
      return false;
    }
    const std::span<const double> theta(z_.data(), n_);
    const int w = n_ + 4;
    ends_.resize(k_);
    if (jacobian) jac_.assign(static_cast<size_t>(k_) * 4 * w, 0.0);
    ok_ = true;
    for (int k = 0; k < k_ && ok_; ++k) {
      const State<double> start = k == 0 ? problem_.problem_case().start : StateAt(z_, n_ + 4 * (k - 1));
      ok_ = jacobian ? problem_.SegmentJacobian(theta, start, begin_[k], begin_[k + 1], &ends_[k],
                                                std::span<double>(jac_).subspan(static_cast<size_t>(k) * 4 * w, 4 * w))
                     : problem_.SegmentEnd(theta, start, begin_[k], begin_[k + 1], &ends_[k]);
    }
    if (jacobian)
      objective_.Charge(4, 1);  // n + 1 for theta's components, 4 for the start states'
    else
      objective_.Charge(1, 0);
    have_g_ = true;
    have_jac_ = jacobian;
    if (!ok_) return false;
    g_.assign(m_, 0.0);
    double violation = 0;
    for (int k = 0; k < k_; ++k) {
      const double e[4] = {ends_[k].q1, ends_[k].q2, ends_[k].dq1, ends_[k].dq2};
      if (k + 1 < k_) {
        for (int i = 0; i < 4; ++i) g_[4 * k + i] = e[i] - z_[n_ + 4 * k + i];
      } else {
        const double target[4] = {target_.q1, target_.q2, target_.dq1, target_.dq2};
        for (size_t t = 0; t < terminal_rows_.size(); ++t)
          g_[4 * k + t] = e[terminal_rows_[t]] - target[terminal_rows_[t]];
      }
    }
    for (double v : g_) violation = std::max(violation, std::abs(v));
    ok_ = std::isfinite(violation);
    // Near feasibility: the true single-shooting point, so the Objective records it (and the eps0
    // target can stop the solve). Once per point.
    if (ok_ && violation < kFeasibleCheck && !checked_ && !objective_.Stop()) {
      checked_ = true;
      objective_.Evaluate(theta);
    }
    return ok_;
  }

  Objective& objective_;
  const SteeringProblem& problem_;
  Bounds box_;
  int n_, k_, nz_, m_ = 0, nnz_ = 0;
  std::vector<int> begin_;          // segment k covers steps [begin_[k], begin_[k + 1])
  std::vector<int> terminal_rows_;  // state components constrained at tf
  State<double> target_;
  std::vector<double> z0_, z_, g_, jac_, final_x_;
  std::vector<State<double>> ends_;
  bool have_g_ = false, have_jac_ = false, checked_ = false, ok_ = false, refused_ = false;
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
        .Add("mu_strategy", &IpoptOptions::mu_strategy, "barrier parameter update (adaptive fails on Case A effort)", {"monotone", "adaptive"})
        .Add("rank_tol", &IpoptOptions::rank_tol,
             "drop constraints whose gradients depend on others at the start; 0 keeps all")
        .Add("limited_memory_max_history", &IpoptOptions::limited_memory_max_history,
             "L-BFGS pairs kept for the Hessian approximation");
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

Result IpoptShooting::Minimize(Objective& objective, const RunContext& run) const {
  const int n = objective.dimension();
  const Bounds box = objective.bounds();
  if (run.start && static_cast<int>(run.start->size()) != n)
    return FinishRun(objective, run, Status::kInvalidOptions, "start has the wrong number of parameters");
  if (objective.problem().num_constraints() <= 0)
    return FinishRun(objective, run, Status::kInvalidOptions, "ipopt.shooting: the problem has no constraints");
  ShootingNlp::Goal goal = ShootingNlp::Goal::kFeasibility;
  HarmonicIndex index;
  if (options_.objective != "feasibility") {
    const auto* steering = dynamic_cast<const SteeringProblem*>(&objective.problem());
    if (!steering)
      return FinishRun(objective, run, Status::kInvalidOptions,
                       "ipopt.shooting: objective '" + options_.objective + "' needs the Pendubot steering problem");
    if (options_.objective == "effort" && steering->layout().num_series() > 1)
      return FinishRun(objective, run, Status::kInvalidOptions,
                       "ipopt.shooting: objective 'effort' covers one torque series; the case has one per active joint");
    index = IndexOf(steering->layout());
    goal = options_.objective == "effort" ? ShootingNlp::Goal::kEffort : ShootingNlp::Goal::kTime;
    if (goal == ShootingNlp::Goal::kTime && index.w < 0)
      return FinishRun(objective, run, Status::kInvalidOptions, "ipopt.shooting: objective 'time' needs w free");
  }
  const std::vector<double> start = StartPoint(run, box);

  try {
    const std::lock_guard<std::mutex> lock(IpoptMutex());  // held for the whole solve (MUMPS)
    Ipopt::SmartPtr<Ipopt::IpoptApplication> app = new Ipopt::IpoptApplication(options_.print_level > 0);
    Ipopt::ApplicationReturnStatus status = Configure(options_, *app);
    if (status != Ipopt::Solve_Succeeded)
      return FinishRun(objective, run, Status::kBackendError, "ipopt: initialisation failed", status,
                       StatusName(status));

    // Independent constraints only: an interior-point method needs a full-rank constraint
    // Jacobian, and the Pendubot's four terminal conditions have rank 3 (constraint_rank.h).
    const int m = objective.problem().num_constraints();
    std::vector<int> kept(m);
    for (int i = 0; i < m; ++i) kept[i] = i;
    if (options_.rank_tol > 0 && m > 1) {
      std::vector<double> c(m), jac(static_cast<size_t>(m) * n);
      if (objective.ConstraintJacobian(start, c, jac)) kept = IndependentRows(jac, m, n, options_.rank_tol);
      if (kept.empty()) kept = {0};
    }
    Ipopt::SmartPtr<ShootingNlp> nlp = new ShootingNlp(objective, goal, index, start, kept);
    status = app->OptimizeTNLP(Ipopt::GetRawPtr(nlp));

    Status mapped = MapStatus(status);
    std::string message = StatusName(status);
    // Our stop (the callback, or an evaluation refused past the budget, which Ipopt reports as an
    // invalid number): FinishRun names target or budget; backend_reason keeps Ipopt's word.
    if (nlp->refused()) mapped = Status::kBudgetExhausted;
    if (mapped == Status::kBudgetExhausted) message.clear();
    // Feasibility, and effort or time when Ipopt did not converge: the lowest ft seen, as for every
    // optimizer (an unconverged last iterate is often a restoration-phase point far from feasible).
    if (goal == ShootingNlp::Goal::kFeasibility || nlp->final_x().empty() || mapped != Status::kConverged)
      return FinishRun(objective, run, mapped, message, status, StatusName(status));

    // Effort and time, converged: report Ipopt's optimum, not the lowest ft.
    RunContext quiet = run;
    quiet.verify = false;
    std::vector<double> x = nlp->final_x();
    for (int j = 0; j < n; ++j) x[j] = std::clamp(x[j], box.lower[j], box.upper[j]);
    const double ft = objective.Evaluate(x);  // one rollout: the fast ft of the reported point
    Result r = FinishRun(objective, quiet, mapped, message, status, StatusName(status));
    r.theta = x;
    r.ft = ft;
    r.rollouts = objective.rollouts();
    r.derivative_rollouts = objective.derivative_rollouts();
    r.cost = objective.cost();
    if (r.status == Status::kTargetReached && !(ft <= objective.budget().target_ft)) r.status = mapped;
    if (run.verify) {
      r.verified = objective.problem().Verify(r.theta);
      r.success = r.verified.ok && r.verified.ft <= objective.problem().eps0();
    } else {
      r.verified = objective.problem().Evaluate(r.theta);
      r.success = false;
    }
    return r;
  } catch (const std::exception& e) {
    return FinishRun(objective, run, Status::kBackendError, std::string("ipopt threw: ") + e.what());
  } catch (...) {
    return FinishRun(objective, run, Status::kBackendError, "ipopt threw an exception");
  }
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
             "L-BFGS pairs kept for the Hessian approximation");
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

Result IpoptMultipleShooting::Minimize(Objective& objective, const RunContext& run) const {
  const int n = objective.dimension();
  const Bounds box = objective.bounds();
  const auto* steering = dynamic_cast<const SteeringProblem*>(&objective.problem());
  if (!steering)
    return FinishRun(objective, run, Status::kInvalidOptions,
                     "ipopt.multiple_shooting: needs the Pendubot steering problem (segment states are its states)");
  if (!steering->has_segments())
    return FinishRun(objective, run, Status::kInvalidOptions,
                     "ipopt.multiple_shooting: segments exist for the two-link model only, not for an n-link chain");
  if (run.start && static_cast<int>(run.start->size()) != n)
    return FinishRun(objective, run, Status::kInvalidOptions, "start has the wrong number of parameters");
  if (options_.segments > steering->steps())
    return FinishRun(objective, run, Status::kInvalidOptions,
                     "ipopt.multiple_shooting: segments exceeds the integrator's steps (" +
                         std::to_string(steering->steps()) + ")");
  const std::vector<double> start = StartPoint(run, box);

  try {
    const std::lock_guard<std::mutex> lock(IpoptMutex());  // held for the whole solve (MUMPS)
    Ipopt::SmartPtr<Ipopt::IpoptApplication> app = new Ipopt::IpoptApplication(options_.print_level > 0);
    Ipopt::ApplicationReturnStatus status = Configure(options_, *app);
    if (status != Ipopt::Solve_Succeeded)
      return FinishRun(objective, run, Status::kBackendError, "ipopt: initialisation failed", status,
                       StatusName(status));

    Ipopt::SmartPtr<MultipleShootingNlp> nlp = new MultipleShootingNlp(objective, *steering, options_.segments);
    if (!nlp->Initialise(start)) {
      objective.Evaluate(start);
      return FinishRun(objective, run, Status::kNumericalFailure,
                       "ipopt.multiple_shooting: the rollout of the start failed");
    }
    status = app->OptimizeTNLP(Ipopt::GetRawPtr(nlp));
    Status mapped = MapStatus(status);
    std::string message = StatusName(status);
    if (nlp->refused()) mapped = Status::kBudgetExhausted;
    if (mapped == Status::kBudgetExhausted) message.clear();
    // The Objective has seen only near-feasible points: record the final iterate's true point.
    objective.Evaluate(nlp->FinalTheta());
    return FinishRun(objective, run, mapped, message, status, StatusName(status));
  } catch (const std::exception& e) {
    return FinishRun(objective, run, Status::kBackendError, std::string("ipopt threw: ") + e.what());
  } catch (...) {
    return FinishRun(objective, run, Status::kBackendError, "ipopt threw an exception");
  }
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
