#include "core/polish.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numeric>

namespace pendubench {
namespace {

// The reference's terminal conditions (q(tf) - qd, q'(tf)); empty where the report has none.
std::vector<double> ReferenceConstraints(const TerminalReport& r) {
  if (!r.ok || r.err_q.empty() || r.dq.size() != r.err_q.size()) return {};
  std::vector<double> c(r.err_q);
  c.insert(c.end(), r.dq.begin(), r.dq.end());
  for (double v : c)
    if (!std::isfinite(v)) return {};
  return c;
}

}  // namespace

PolishOutcome PolishOnReference(Objective& objective, std::span<const double> theta, const TerminalReport& report) {
  PolishOutcome out;
  out.theta.assign(theta.begin(), theta.end());
  out.report = report;
  const Problem& problem = objective.problem();
  const double eps0 = problem.eps0();
  if (Judge(report, eps0) == Verdict::kSuccess) return out;
  std::vector<double> c = ReferenceConstraints(report);
  const int m = problem.num_constraints(), n = problem.num_parameters();
  if (static_cast<int>(c.size()) != m) return out;
  const double reach = std::sqrt(std::inner_product(c.begin(), c.end(), c.begin(), 0.0));
  if (!(reach <= polish::kReach)) return out;
  out.tried = true;
  const long cost_before = objective.cost();
  const bool was_polishing = objective.polishing();
  objective.set_polishing(true);
  const std::vector<int> rows = problem.independent_constraints();
  const Bounds box = problem.bounds();
  std::vector<double> c_fast(m), jacobian(static_cast<size_t>(m) * n);
  for (int step = 0; step < polish::kMaxSteps; ++step) {
    if (!objective.ConstraintJacobian(out.theta, c_fast, jacobian)) break;
    ++out.jacobians;
    const int k = static_cast<int>(rows.size());
    Eigen::MatrixXd J(k, n);
    Eigen::VectorXd b(k);
    for (int i = 0; i < k; ++i) {
      for (int j = 0; j < n; ++j) J(i, j) = jacobian[static_cast<size_t>(rows[i]) * n + j];
      b(i) = c[rows[i]];
    }
    Eigen::MatrixXd G = J * J.transpose();
    const double lambda = 1e-12 * std::max(1.0, G.trace() / k);
    G.diagonal().array() += lambda;
    const Eigen::VectorXd delta = -J.transpose() * G.ldlt().solve(b);
    if (!delta.allFinite()) break;
    bool accepted = false;
    double t = 1.0;
    for (int h = 0; h <= polish::kMaxHalvings && !accepted; ++h, t *= 0.5) {
      std::vector<double> y(out.theta);
      for (int j = 0; j < n; ++j) y[j] = std::clamp(y[j] + t * delta(j), box.lower[j], box.upper[j]);
      objective.ChargeReferenceSolve();
      ++out.verifications;
      const TerminalReport r = problem.Verify(y);
      const std::vector<double> cy = ReferenceConstraints(r);
      if (cy.size() == c.size() && r.ft < out.report.ft) {
        out.theta = std::move(y);
        out.report = r;
        c = cy;
        accepted = true;
      }
    }
    if (!accepted) break;
    ++out.steps;
    if (Judge(out.report, eps0) == Verdict::kSuccess) {
      out.success = true;
      break;
    }
  }
  objective.set_polishing(was_polishing);
  out.cost = objective.cost() - cost_before;
  return out;
}

}  // namespace pendubench
