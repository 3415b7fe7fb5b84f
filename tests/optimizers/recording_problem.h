// A Problem that forwards to another and checks every point any method is given against the
// bounds, so tests can see that an optimizer stays inside them. Thread-safe: the Objective
// evaluates batches in parallel.
#pragma once

#include <algorithm>
#include <atomic>
#include <mutex>
#include <sstream>
#include <string>
#include <vector>

#include "core/problem_interface.h"

namespace pendubench::testing {

class RecordingProblem final : public Problem {
 public:
  explicit RecordingProblem(const Problem& inner) : inner_(inner), box_(inner.bounds()) {}

  int num_parameters() const override { return inner_.num_parameters(); }
  Bounds bounds() const override { return box_; }
  int num_residuals() const override { return inner_.num_residuals(); }
  int num_constraints() const override { return inner_.num_constraints(); }
  double eps0() const override { return inner_.eps0(); }

  double Fitness(std::span<const double> x) const override { return Check(x), inner_.Fitness(x); }
  bool Residuals(std::span<const double> x, std::span<double> r) const override {
    return Check(x), inner_.Residuals(x, r);
  }
  bool Jacobian(std::span<const double> x, std::span<double> r, std::span<double> j) const override {
    return Check(x), inner_.Jacobian(x, r, j);
  }
  bool Constraints(std::span<const double> x, std::span<double> c, double* f) const override {
    return Check(x), inner_.Constraints(x, c, f);
  }
  bool ConstraintJacobian(std::span<const double> x, std::span<double> c, std::span<double> j,
                          double* f) const override {
    return Check(x), inner_.ConstraintJacobian(x, c, j, f);
  }
  TerminalReport Verify(std::span<const double> x) const override { return inner_.Verify(x); }
  TerminalReport Evaluate(std::span<const double> x) const override { return inner_.Evaluate(x); }
  // Capabilities pass through (segment evaluations are not recorded: their theta is checked by the
  // single-shooting evaluations the method makes too).
  std::vector<std::string> parameter_names() const override { return inner_.parameter_names(); }
  std::vector<int> independent_constraints() const override { return inner_.independent_constraints(); }
  std::vector<double> periods() const override { return inner_.periods(); }
  const ShootingSegments* segments() const override { return inner_.segments(); }
  bool has_effort_and_duration() const override { return inner_.has_effort_and_duration(); }
  bool duration_is_free() const override { return inner_.duration_is_free(); }
  double Effort(std::span<const double> x, std::span<double> g) const override { return Check(x), inner_.Effort(x, g); }
  double Duration(std::span<const double> x, std::span<double> g) const override {
    return Check(x), inner_.Duration(x, g);
  }

  long points() const { return points_; }
  // Every point evaluated, sorted (the order of a parallel batch is not defined).
  std::vector<std::vector<double>> SortedHistory() const {
    std::lock_guard<std::mutex> lock(mu_);
    std::vector<std::vector<double>> h = history_;
    std::sort(h.begin(), h.end());
    return h;
  }
  long violations() const { return violations_; }
  std::string first_violation() const {
    std::lock_guard<std::mutex> lock(mu_);
    return first_violation_;
  }

 private:
  void Check(std::span<const double> x) const {
    ++points_;
    {
      std::lock_guard<std::mutex> lock(mu_);
      history_.emplace_back(x.begin(), x.end());
    }
    bool inside = static_cast<int>(x.size()) == num_parameters();
    for (size_t j = 0; inside && j < x.size(); ++j) inside = x[j] >= box_.lower[j] && x[j] <= box_.upper[j];
    if (inside) return;
    if (violations_++ == 0) {
      std::ostringstream s;
      s.precision(17);
      s << "(";
      for (size_t j = 0; j < x.size(); ++j) s << (j ? ", " : "") << x[j];
      s << ")";
      std::lock_guard<std::mutex> lock(mu_);
      first_violation_ = s.str();
    }
  }

  const Problem& inner_;
  const Bounds box_;
  mutable std::atomic<long> points_{0}, violations_{0};
  mutable std::mutex mu_;
  mutable std::string first_violation_;
  mutable std::vector<std::vector<double>> history_;
};

}  // namespace pendubench::testing
