// SteeringProblem: the one source of truth for what every optimizer minimises. theta (the free
// controller parameters) -> terminal state x(tf) by the fast fixed-step rollout -> the paper's fitness
// (eq. 19), its least-squares residual form, the terminal equality constraints, and their exact
// Jacobians by forward-mode autodiff through the same rollout. Verify() re-simulates with CVODES.
//
// Immutable after construction; every method is const, thread-safe and allocation-free except
// Verify and Trajectory.
#pragma once

#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "core/batch.h"
#include "core/case.h"
#include "core/chain_problem.h"
#include "core/fourier.h"
#include "core/model.h"
#include "core/problem_interface.h"
#include "core/reference.h"
#include "core/rollout.h"

namespace pendubench {

// The two-link Pendubot is computed here; a case with an n-link chain (Case::chain) is delegated to
// ChainSteering (core/chain_problem.h) behind the same methods, with 2 n residuals and constraints.
// The two-link-only methods (model, Terminal, SegmentEnd/SegmentJacobian, Trajectory) throw
// std::logic_error on a chain; the segments capability is the chain's own (state (q, q'), 2 n numbers).
class SteeringProblem final : public Problem, private ShootingSegments {
 public:
  static constexpr int kNumResiduals = 4;    // two links: (sqrt(b1) dq1, sqrt(b2) dq2, R^T q'/sqrt 2)
  static constexpr int kNumConstraints = 4;  // two links: (q1 - q1d, q2 - q2d, q1', q2') at tf

  explicit SteeringProblem(Case c);

  const Case& problem_case() const { return case_; }
  int links() const { return case_.links(); }
  // The chain behind an n-link case, null for the two-link Pendubot.
  const ChainSteering* chain() const { return chain_.get(); }
  const PendubotModel& model() const;
  const ControllerLayout& layout() const { return case_.layout; }
  int num_parameters() const override { return case_.layout.num_free(); }
  Bounds bounds() const override { return case_.layout.bounds(); }
  int num_residuals() const override { return chain_ ? chain_->num_residuals() : kNumResiduals; }
  int num_constraints() const override { return chain_ ? chain_->num_constraints() : kNumConstraints; }
  double eps0() const override { return case_.eps0; }
  int steps() const override { return chain_ ? chain_->steps() : grid_.steps(); }

  std::vector<std::string> parameter_names() const override { return case_.layout.free_names(); }
  // (q1, q2, q2') at tf when the start has no angular momentum about joint 1: then L(tf) = L(0) = 0
  // for every theta (a zero-mean torque, eq. 11), and q2'(tf) = 0 with L(tf) = 0 gives q1'(tf) = 0
  // because M11 > 0. All four otherwise.
  std::vector<int> independent_constraints() const override;
  const ShootingSegments* segments() const override {
    return chain_ ? static_cast<const ShootingSegments*>(chain_.get()) : this;
  }
  bool has_effort_and_duration() const override { return true; }
  bool duration_is_free() const override { return layout().parameters()[0].free; }
  // Integral of u^2 over one period: (tf / 2) sum A_i^2 = (pi / w) sum A_i^2, summed over the active
  // joints' series. Duration: 2 pi / w.
  double Effort(std::span<const double> theta, std::span<double> gradient) const override;
  double Duration(std::span<const double> theta, std::span<double> gradient) const override;

  // eq. 19: E(tf) + beta1 (q1(tf) - q1d)^2 + beta2 (q2(tf) - q2d)^2. kFailureFitness on failure.
  double Fitness(std::span<const double> theta) const override;
  // The same fitness for many points, SIMD lanes at a time (core/batch.h, the widest path this CPU
  // runs), for the two-link model and for a chain; each ft[i] equals Fitness(thetas[i]).
  int batch_lanes() const override;
  void FitnessBatch(std::span<const std::vector<double>> thetas, std::span<double> ft) const override;
  // The same on a chosen path (tests and benchmarks compare them); throws std::invalid_argument on a
  // path this CPU cannot run or a size mismatch.
  void FitnessBatch(std::span<const std::vector<double>> thetas, std::span<double> ft, SimdPath path) const;
  // r with |r|^2 = ft (Cholesky form of E). False (r filled with NaN) on failure.
  bool Residuals(std::span<const double> theta, std::span<double> r) const override;
  // r and dr/dtheta, row-major kNumResiduals x n. False on failure.
  bool Jacobian(std::span<const double> theta, std::span<double> r, std::span<double> jacobian) const override;
  // c = (q1(tf) - q1d, q2(tf) - q2d, q1'(tf), q2'(tf)); dc/dtheta row-major 4 x n.
  // ft comes from the same terminal state.
  bool Constraints(std::span<const double> theta, std::span<double> c, double* fitness) const override;
  bool ConstraintJacobian(std::span<const double> theta, std::span<double> c, std::span<double> jacobian,
                          double* fitness) const override;
  // x(tf) by the fast integrator. False on failure.
  bool Terminal(std::span<const double> theta, State<double>* x) const;

  // Multiple shooting: the state after the grid steps [step_begin, step_end) from start (the state
  // at step_begin), by the same integrator; chaining segments over [0, steps()) from the case's
  // start reproduces Terminal. SegmentJacobian adds d end / d(theta, start), row-major 4 x (n + 4)
  // (the theta columns first). False on failure (bad theta, non-finite state); throws
  // std::invalid_argument on a bad step range or Jacobian size.
  bool SegmentEnd(std::span<const double> theta, const State<double>& start, int step_begin, int step_end,
                  State<double>* end) const;
  bool SegmentJacobian(std::span<const double> theta, const State<double>& start, int step_begin, int step_end,
                       State<double>* end, std::span<double> jacobian) const;

  // Whether the fast integrator can be trusted at theta: the largest difference between its
  // terminal state and the same rollout at twice the steps (for the 8th-order scheme almost all of
  // the coarse one's error), in rad and rad/s; infinity on failure. About 3 rollouts' time, for
  // reports and runs: the optimizers keep seeing the fast figure.
  double FastError(std::span<const double> theta) const;
  // Above it the fast figure is not trusted: a tenth of the paper's velocity tolerance (1e-5 rad/s);
  // the default 80 steps give about 2e-11 at the printed Case A solution.
  static constexpr double kFastErrorTolerance = 1e-6;

  // The terminal report from the fast integrator and from the CVODES reference.
  TerminalReport Evaluate(std::span<const double> theta) const override;
  TerminalReport Verify(std::span<const double> theta) const override;
  TerminalReport Verify(std::span<const double> theta, const ReferenceOptions& options) const;
  ReferenceOptions reference_options() const;

  // A sampled open-loop trajectory: by the fast integrator over [0, tf] (every step), or by the
  // reference over [0, max(horizon_s, tf)] every sample_dt.
  std::vector<Sample> Trajectory(std::span<const double> theta, bool reference, double horizon_s,
                                 double sample_dt) const;

  Harmonics<double> HarmonicsOf(std::span<const double> theta) const;

 private:
  // ShootingSegments, on the state (q1, q2, q1', q2') and the grid's steps.
  int state_size() const override { return 4; }
  std::vector<double> initial_state() const override;
  std::vector<double> target_state() const override;
  std::vector<int> terminal_rows() const override { return independent_constraints(); }
  bool Segment(std::span<const double> theta, std::span<const double> start, int step_begin, int step_end,
               std::span<double> end, std::span<double> jacobian) const override;

  template <typename T>
  void ResidualsFromState(const State<T>& x, T* r) const;
  TerminalReport ReportFrom(const State<double>& x, std::span<const double> theta, const char* integrator) const;
  bool CheckTheta(std::span<const double> theta) const;
  void RequireTwoLink(const char* what) const;
  double FitnessFromConstraints(std::span<const double> c) const;
  double FitnessFromState(const State<double>& x) const;

  Case case_;
  std::shared_ptr<const ChainSteering> chain_;  // null: the two-link Pendubot below
  std::optional<PendubotModel> model_;
  TimeGrid grid_;
  TimeGrid fine_grid_;  // twice the steps, for FastError
  double sqrt_beta1_, sqrt_beta2_;
};

}  // namespace pendubench
