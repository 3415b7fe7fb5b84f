#include "optimizers/collocation_ipopt.h"

#include <coin/IpIpoptApplication.hpp>
#include <coin/IpIpoptData.hpp>
#include <coin/IpTNLP.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <mutex>
#include <stdexcept>

#include "optimizers/ipopt_common.h"

namespace pendubench {
namespace {

using Ipopt::Index;
using Ipopt::Number;

class CollocationNlp final : public Ipopt::TNLP {
 public:
  CollocationNlp(const HermiteSimpson& t, std::vector<double> start, bool hessian)
      : t_(t), start_(std::move(start)), hessian_(hessian) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag, IndexStyleEnum& style) override {
    n = t_.num_variables();
    m = t_.num_constraints();
    nnz_jac_g = t_.jacobian_nonzeros();
    nnz_h_lag = hessian_ ? t_.hessian_nonzeros() : 0;
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index, Number* x_l, Number* x_u, Index m, Number* g_l, Number* g_u) override {
    t_.VariableBounds(x_l, x_u);
    std::fill(g_l, g_l + m, 0.0);
    std::fill(g_u, g_u + m, 0.0);
    return true;
  }

  bool get_starting_point(Index, bool init_x, Number* x, bool, Number*, Number*, Index, bool, Number*) override {
    if (init_x) std::copy(start_.begin(), start_.end(), x);
    return true;
  }

  bool eval_f(Index, const Number* x, bool, Number& f) override {
    f = t_.Objective(x);
    return std::isfinite(f);
  }
  bool eval_grad_f(Index, const Number* x, bool, Number* g) override {
    t_.ObjectiveGradient(x, g);
    return true;
  }
  bool eval_g(Index, const Number* x, bool, Index, Number* g) override { return t_.Defects(x, g); }
  bool eval_jac_g(Index, const Number* x, bool, Index, Index, Index* rows, Index* cols, Number* values) override {
    if (values == nullptr) {
      t_.JacobianStructure(rows, cols);
      return true;
    }
    return t_.DefectJacobian(x, values);
  }

  bool eval_h(Index, const Number* x, bool, Number obj_factor, Index, const Number* lambda, bool, Index, Index* rows,
              Index* cols, Number* values) override {
    if (values == nullptr) {
      t_.HessianStructure(rows, cols);
      return true;
    }
    return t_.LagrangianHessian(x, obj_factor, lambda, values);
  }

  void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number*, const Number*, Index,
                         const Number*, const Number*, Number, const Ipopt::IpoptData* data,
                         Ipopt::IpoptCalculatedQuantities*) override {
    final_x_.assign(x, x + n);
    if (data != nullptr) iterations_ = data->iter_count();
  }

  const std::vector<double>& final_x() const { return final_x_; }
  int iterations() const { return iterations_; }

 private:
  const HermiteSimpson& t_;
  std::vector<double> start_, final_x_;
  bool hessian_;
  int iterations_ = 0;
};

}  // namespace

void CollocationSolverOptions::Validate() const {
  auto require = [](bool ok, const char* name, const char* what) {
    if (!ok) throw std::invalid_argument(std::string("collocation solver: ") + name + ": " + what);
  };
  require(tol > 0, "tol", "must be > 0");
  require(constr_viol_tol > 0, "constr_viol_tol", "must be > 0");
  require(max_iter >= 0, "max_iter", "must be >= 0");
  require(print_level >= 0 && print_level <= 12, "print_level", "must be in 0..12");
  require(hessian == "staged" || hessian == "differenced" || hessian == "limited-memory", "hessian",
          "must be staged, differenced or limited-memory");
  require(staged_tol > 0, "staged_tol", "must be > 0");
  require(limited_memory_max_history >= 1, "limited_memory_max_history", "must be >= 1");
}

namespace {

// One Ipopt solve from out->z; the final iterate replaces out->z, iterations add up.
void Phase(const HermiteSimpson& transcription, const CollocationSolverOptions& options, bool differenced, double tol,
           CollocationSolution* out) {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = new Ipopt::IpoptApplication(options.print_level > 0);
  Ipopt::SmartPtr<Ipopt::OptionsList> o = app->Options();
  o->SetStringValue("sb", "yes");  // no banner
  o->SetIntegerValue("print_level", options.print_level);
  o->SetStringValue("hessian_approximation", differenced ? "exact" : "limited-memory");
  o->SetIntegerValue("limited_memory_max_history", options.limited_memory_max_history);
  o->SetNumericValue("tol", tol);
  o->SetNumericValue("constr_viol_tol", std::max(options.constr_viol_tol, tol));
  o->SetNumericValue("acceptable_tol", tol);  // "acceptable" must not mean less accurate
  o->SetNumericValue("acceptable_constr_viol_tol", std::max(options.constr_viol_tol, tol));
  o->SetIntegerValue("max_iter", options.max_iter);
  o->SetNumericValue("bound_relax_factor", 0.0);  // |u| <= umax exactly
  o->SetStringValue("honor_original_bounds", "yes");
  Ipopt::ApplicationReturnStatus status = app->Initialize("");
  if (status == Ipopt::Solve_Succeeded) {
    Ipopt::SmartPtr<CollocationNlp> nlp = new CollocationNlp(transcription, out->z, differenced);
    status = app->OptimizeTNLP(Ipopt::GetRawPtr(nlp));
    if (!nlp->final_x().empty()) out->z = nlp->final_x();
    out->iterations += nlp->iterations();
  }
  out->status = IpoptStatusName(status);
  out->converged = status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level;
}

}  // namespace

CollocationSolution SolveCollocation(const HermiteSimpson& transcription, const std::vector<double>& guess,
                                     const CollocationSolverOptions& options) {
  options.Validate();
  const int nv = transcription.num_variables();
  if (static_cast<int>(guess.size()) != nv)
    throw std::invalid_argument("collocation solver: guess has " + std::to_string(guess.size()) +
                                " values, the transcription " + std::to_string(nv));
  std::vector<double> lower(nv), upper(nv), start(guess);
  transcription.VariableBounds(lower.data(), upper.data());
  for (int j = 0; j < nv; ++j) start[j] = std::clamp(start[j], lower[j], upper[j]);

  CollocationSolution out;
  const auto t0 = std::chrono::steady_clock::now();
  {
    const std::lock_guard<std::mutex> lock(IpoptMutex());
    out.z = start;
    if (options.hessian == "limited-memory") {
      Phase(transcription, options, false, options.tol, &out);
    } else if (options.hessian == "differenced") {
      Phase(transcription, options, true, options.tol, &out);
    } else {  // staged
      Phase(transcription, options, false, options.staged_tol, &out);
      if (out.converged || out.status == "Restoration_Failed") Phase(transcription, options, true, options.tol, &out);
    }
  }
  out.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.objective = transcription.Objective(out.z.data());
  std::vector<double> c(transcription.num_constraints());
  if (transcription.Defects(out.z.data(), c.data())) {
    for (double v : c) out.max_defect = std::max(out.max_defect, std::abs(v));
  } else {
    out.max_defect = std::numeric_limits<double>::infinity();
    out.converged = false;
  }
  return out;
}

}  // namespace pendubench
