// Smooth test problems with known minima, implementing the same Problem interface the Pendubot
// uses, so every optimizer is checked on them through the Objective. Verify re-evaluates exactly.
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "core/problem_interface.h"

namespace pendubench::testing {

// Least-squares test problem: fitness = |r(x)|^2, constraints c(x) = x - x* (a unique feasible
// point at the minimiser).
class LeastSquaresTestProblem : public Problem {
 public:
  LeastSquaresTestProblem(std::string name, std::vector<double> lower, std::vector<double> upper,
                          std::vector<double> minimiser, double eps0)
      : name_(std::move(name)),
        lower_(std::move(lower)),
        upper_(std::move(upper)),
        xstar_(std::move(minimiser)),
        eps0_(eps0) {}

  int num_parameters() const override { return static_cast<int>(lower_.size()); }
  Bounds bounds() const override { return {lower_, upper_}; }
  int num_constraints() const override { return num_parameters(); }
  double eps0() const override { return eps0_; }
  const std::vector<double>& minimiser() const { return xstar_; }

  double Fitness(std::span<const double> x) const override {
    std::vector<double> r(num_residuals());
    if (!Residuals(x, r)) return kFailureFitness;
    double s = 0;
    for (double v : r) s += v * v;
    return std::isfinite(s) ? std::min(s, kFailureFitness) : kFailureFitness;
  }
  bool Jacobian(std::span<const double> x, std::span<double> r, std::span<double> j) const override {
    if (!Residuals(x, r)) return false;
    ResidualJacobian(x, j);
    return true;
  }
  bool Constraints(std::span<const double> x, std::span<double> c, double* fitness) const override {
    for (size_t i = 0; i < x.size(); ++i) c[i] = x[i] - xstar_[i];
    if (fitness) *fitness = Fitness(x);
    return Finite(x);
  }
  bool ConstraintJacobian(std::span<const double> x, std::span<double> c, std::span<double> j,
                          double* fitness) const override {
    const int n = num_parameters();
    for (int i = 0; i < n * n; ++i) j[i] = 0;
    for (int i = 0; i < n; ++i) j[i * n + i] = 1;
    return Constraints(x, c, fitness);
  }
  TerminalReport Verify(std::span<const double> x) const override { return Evaluate(x); }
  TerminalReport Evaluate(std::span<const double> x) const override {
    TerminalReport rep;
    rep.integrator = name_;
    rep.ft = Fitness(x);
    rep.ok = Finite(x) && rep.ft < kFailureFitness;
    if (!rep.ok) rep.message = "non-finite point";
    return rep;
  }

 protected:
  virtual void ResidualJacobian(std::span<const double> x, std::span<double> j) const = 0;
  static bool Finite(std::span<const double> x) {
    for (double v : x)
      if (!std::isfinite(v)) return false;
    return true;
  }

 private:
  std::string name_;
  std::vector<double> lower_, upper_, xstar_;
  double eps0_;
};

// sum_i (x_i - s_i)^2 over [-h, h]^n, minimum 0 at s (by default s_i = 1.3 - 0.7 i, h = 5).
class ShiftedSphere final : public LeastSquaresTestProblem {
 public:
  explicit ShiftedSphere(int n, double eps0 = 1e-12) : ShiftedSphere(Shift(n), 5.0, eps0) {}
  ShiftedSphere(std::vector<double> shift, double half_width, double eps0 = 1e-12)
      : LeastSquaresTestProblem("sphere", std::vector<double>(shift.size(), -half_width),
                                std::vector<double>(shift.size(), half_width), shift, eps0) {}
  int num_residuals() const override { return num_parameters(); }
  bool Residuals(std::span<const double> x, std::span<double> r) const override {
    for (size_t i = 0; i < x.size(); ++i) r[i] = x[i] - minimiser()[i];
    return Finite(x);
  }

 private:
  void ResidualJacobian(std::span<const double> x, std::span<double> j) const override {
    const int n = num_parameters();
    for (int i = 0; i < n * n; ++i) j[i] = 0;
    for (int i = 0; i < n; ++i) j[i * n + i] = 1;
  }
  static std::vector<double> Shift(int n) {
    std::vector<double> s(n);
    for (int i = 0; i < n; ++i) s[i] = 1.3 - 0.7 * i;
    return s;
  }
};

// 2-D Rosenbrock as residuals (10 (x2 - x1^2), 1 - x1) over [-2, 2]^2, minimum 0 at (1, 1).
class Rosenbrock final : public LeastSquaresTestProblem {
 public:
  explicit Rosenbrock(double eps0 = 1e-8)
      : LeastSquaresTestProblem("rosenbrock", {-2.0, -2.0}, {2.0, 2.0}, {1.0, 1.0}, eps0) {}
  int num_residuals() const override { return 2; }
  bool Residuals(std::span<const double> x, std::span<double> r) const override {
    r[0] = 10 * (x[1] - x[0] * x[0]);
    r[1] = 1 - x[0];
    return Finite(x);
  }

 private:
  void ResidualJacobian(std::span<const double> x, std::span<double> j) const override {
    j[0] = -20 * x[0];
    j[1] = 10;
    j[2] = -1;
    j[3] = 0;
  }
};

// A problem whose every evaluation fails (NaN everywhere): optimizers must return a status.
class NanProblem final : public LeastSquaresTestProblem {
 public:
  NanProblem() : LeastSquaresTestProblem("nan", {-1, -1, -1}, {1, 1, 1}, {0, 0, 0}, 1e-10) {}
  int num_residuals() const override { return 3; }
  bool Residuals(std::span<const double>, std::span<double> r) const override {
    for (double& v : r) v = std::nan("");
    return false;
  }
  double Fitness(std::span<const double>) const override { return kFailureFitness; }
  bool Constraints(std::span<const double>, std::span<double> c, double* fitness) const override {
    for (double& v : c) v = std::nan("");
    if (fitness) *fitness = kFailureFitness;
    return false;
  }

 private:
  void ResidualJacobian(std::span<const double>, std::span<double> j) const override {
    for (double& v : j) v = std::nan("");
  }
};

}  // namespace pendubench::testing
