// Analytic FitnessFunctions for optimizer tests: smooth problems with a known minimum, evaluated
// through the same Objective as the Pendubot.
#pragma once

#include <algorithm>
#include <mutex>
#include <span>
#include <vector>

#include "core/fitness_function.h"

namespace pendubench::testing {

// sum (x_j - c_j)^2 on a box; minimum 0 at c. Least-squares form r_j = x_j - c_j.
class ShiftedSphere : public FitnessFunction {
 public:
  ShiftedSphere(std::vector<double> centre, double half_width) : centre_(std::move(centre)), half_width_(half_width) {}
  int num_parameters() const override { return static_cast<int>(centre_.size()); }
  Bounds bounds() const override {
    return {std::vector<double>(centre_.size(), -half_width_), std::vector<double>(centre_.size(), half_width_)};
  }
  double Fitness(std::span<const double> x) const override {
    double s = 0;
    for (size_t j = 0; j < centre_.size(); ++j) s += (x[j] - centre_[j]) * (x[j] - centre_[j]);
    return s;
  }
  int num_residuals() const override { return num_parameters(); }
  bool Residuals(std::span<const double> x, std::span<double> r) const override {
    for (size_t j = 0; j < centre_.size(); ++j) r[j] = x[j] - centre_[j];
    return true;
  }
  bool Jacobian(std::span<const double> x, std::span<double> r, std::span<double> jac) const override {
    const size_t n = centre_.size();
    std::fill(jac.begin(), jac.end(), 0.0);
    for (size_t j = 0; j < n; ++j) jac[j * n + j] = 1;
    return Residuals(x, r);
  }

 private:
  std::vector<double> centre_;
  double half_width_;
};

// 2-D Rosenbrock (1 - x)^2 + 100 (y - x^2)^2 on [-2, 2]^2; minimum 0 at (1, 1).
// Least-squares form r = (1 - x, 10 (y - x^2)).
class Rosenbrock2 : public FitnessFunction {
 public:
  int num_parameters() const override { return 2; }
  Bounds bounds() const override { return {{-2, -2}, {2, 2}}; }
  double Fitness(std::span<const double> x) const override {
    return (1 - x[0]) * (1 - x[0]) + 100 * (x[1] - x[0] * x[0]) * (x[1] - x[0] * x[0]);
  }
  int num_residuals() const override { return 2; }
  bool Residuals(std::span<const double> x, std::span<double> r) const override {
    r[0] = 1 - x[0];
    r[1] = 10 * (x[1] - x[0] * x[0]);
    return true;
  }
  bool Jacobian(std::span<const double> x, std::span<double> r, std::span<double> jac) const override {
    jac[0] = -1;
    jac[1] = 0;
    jac[2] = -20 * x[0];
    jac[3] = 10;
    return Residuals(x, r);
  }
};

// Wraps a function and records every point it is asked to evaluate (thread-safe), so tests can
// compare whole evaluation histories.
class RecordingFunction : public FitnessFunction {
 public:
  explicit RecordingFunction(const FitnessFunction& f) : f_(f) {}
  int num_parameters() const override { return f_.num_parameters(); }
  Bounds bounds() const override { return f_.bounds(); }
  double Fitness(std::span<const double> x) const override {
    const double v = f_.Fitness(x);
    std::vector<double> row(x.begin(), x.end());
    row.push_back(v);
    std::lock_guard<std::mutex> lock(mu_);
    points_.push_back(std::move(row));
    return v;
  }
  // Every (x, ft) evaluated, sorted: parallel evaluation changes only the order within a batch.
  std::vector<std::vector<double>> SortedHistory() const {
    std::vector<std::vector<double>> p = points_;
    std::sort(p.begin(), p.end());
    return p;
  }

 private:
  const FitnessFunction& f_;
  mutable std::mutex mu_;
  mutable std::vector<std::vector<double>> points_;
};

}  // namespace pendubench::testing
