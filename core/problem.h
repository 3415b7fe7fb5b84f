// SteeringProblem: the one source of truth for what every optimizer minimises. theta (the free
// controller parameters) -> terminal state x(tf) by the fast fixed-step rollout -> the paper's fitness
// (eq. 19), its least-squares residual form, the terminal equality constraints, and their exact
// Jacobians by forward-mode autodiff through the same rollout. Verify() re-simulates with CVODES.
// The same for every arm a case poses: two links (the paper's) or a chain of up to kMaxLinks.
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
#include "core/fidelity.h"
#include "core/fourier.h"
#include "core/model.h"
#include "core/problem_interface.h"
#include "core/reference.h"

namespace pendubench {

// Every case is a planar chain (the paper's Pendubot: two links, joint 2 passive), computed by
// ChainSteering (core/chain_problem.h) for its n at compile time: 2 n residuals and constraints, the
// state (q, q') of 2 n numbers. One path for every n: no method here asks which arm it holds.
class SteeringProblem final : public Problem {
 public:
  // The fast integrator takes the case's [integrator] steps, else the steps ChooseFidelity picks.
  explicit SteeringProblem(Case c);
  // With the Jacobians and the shooting segments' derivatives on a chosen path (the default is
  // BestSimdPath(); every path gives the same bits, tests compare them). Throws
  // std::invalid_argument on a path this CPU cannot run.
  SteeringProblem(Case c, SimdPath tangent_path);
  // At a given fidelity (its steps), whatever the case file says.
  SteeringProblem(Case c, SimdPath tangent_path, FidelityChoice fidelity);

  const Case& problem_case() const { return case_; }
  int links() const { return case_.links(); }
  const ControllerLayout& layout() const { return case_.layout; }
  int num_parameters() const override { return case_.layout.num_free(); }
  Bounds bounds() const override { return case_.layout.bounds(); }
  int num_residuals() const override { return impl_->num_residuals(); }
  int num_constraints() const override { return impl_->num_constraints(); }
  int state_size() const { return 2 * links(); }
  double eps0() const override { return case_.eps0; }
  int steps() const { return impl_->steps(); }
  // The fast integrator's fidelity: the case file's [integrator] steps, or the project's choice
  // (core/fidelity.h), which problem_case().integrator.steps then holds.
  const FidelityChoice& fidelity() const { return fidelity_; }
  int rollout_weight() const override { return fidelity_.weight(); }
  // Twice the steps, for an automatic fidelity below fidelity::kMaxRefinedSteps; null otherwise (an
  // explicit [integrator] steps is the user's to keep).
  std::unique_ptr<const Problem> Refined() const override;

  std::vector<std::string> parameter_names() const override { return case_.layout.free_names(); }
  std::vector<double> periods() const override { return case_.layout.free_periods(); }
  // All of (q(tf) - qd, q'(tf)) but q1'(tf) when the start has no angular momentum about joint 1
  // (core/chain_problem.h says why); all 2 n rows otherwise.
  std::vector<int> independent_constraints() const override { return impl_->independent_constraints(); }
  const ShootingSegments* segments() const override { return impl_.get(); }
  bool has_effort_and_duration() const override { return true; }
  bool duration_is_free() const override { return layout().parameters()[0].free; }
  // Integral of u^2 over one period: (tf / 2) sum A_i^2 = (pi / w) sum A_i^2, summed over the active
  // joints' series. Duration: 2 pi / w.
  double Effort(std::span<const double> theta, std::span<double> gradient) const override;
  double Duration(std::span<const double> theta, std::span<double> gradient) const override;

  // eq. 19: E(tf) + sum_j beta_j (q_j(tf) - q_jd)^2. kFailureFitness on failure.
  double Fitness(std::span<const double> theta) const override { return impl_->Fitness(theta); }
  // The same fitness for many points, SIMD lanes at a time (core/batch.h, the widest path this CPU
  // runs); each ft[i] equals Fitness(thetas[i]).
  int batch_lanes() const override;
  void FitnessBatch(std::span<const std::vector<double>> thetas, std::span<double> ft) const override;
  // The same on a chosen path (tests and benchmarks compare them); throws std::invalid_argument on a
  // path this CPU cannot run or a size mismatch.
  void FitnessBatch(std::span<const std::vector<double>> thetas, std::span<double> ft, SimdPath path) const;
  // c = (q(tf) - qd, q'(tf)) and ft of each point in SIMD lanes, each equal to Constraints' to the bit.
  void ConstraintsBatch(std::span<const std::vector<double>> thetas, std::span<double> c,
                        std::span<double> ft) const override;
  void ConstraintsBatch(std::span<const std::vector<double>> thetas, std::span<double> c, std::span<double> ft,
                        SimdPath path) const;
  // r with |r|^2 = ft: (sqrt(beta_j) (q_j(tf) - q_jd), then E's roots). False (r filled with NaN) on failure.
  bool Residuals(std::span<const double> theta, std::span<double> r) const override {
    return impl_->Residuals(theta, r);
  }
  // r and dr/dtheta, row-major 2 n x parameters. False on failure.
  bool Jacobian(std::span<const double> theta, std::span<double> r, std::span<double> jacobian) const override {
    return impl_->Jacobian(theta, r, jacobian);
  }
  // c = (q(tf) - qd, q'(tf)); dc/dtheta row-major 2 n x parameters. ft comes from the same terminal state.
  bool Constraints(std::span<const double> theta, std::span<double> c, double* fitness) const override {
    return impl_->Constraints(theta, c, fitness);
  }
  bool ConstraintJacobian(std::span<const double> theta, std::span<double> c, std::span<double> jacobian,
                          double* fitness) const override {
    return impl_->ConstraintJacobian(theta, c, jacobian, fitness);
  }
  // x(tf) = (q_1..q_n, q_1'..q_n') by the fast integrator. False on failure.
  bool Terminal(std::span<const double> theta, std::span<double> x) const { return impl_->Terminal(theta, x); }
  // The energy (eq. 5) and the angular momentum about joint 1 of a state (q, q').
  double KineticEnergy(std::span<const double> x) const { return impl_->KineticEnergy(x); }
  double AngularMomentum(std::span<const double> x) const { return impl_->AngularMomentum(x); }

  // Whether the fast integrator can be trusted at theta: the largest difference between its
  // terminal state and the same rollout at twice the steps (for the 8th-order scheme almost all of
  // the coarse one's error), in rad and rad/s over every joint; infinity on failure. About 3
  // rollouts' time, for reports and runs: the optimizers keep seeing the fast figure.
  double FastError(std::span<const double> theta) const { return impl_->FastError(theta); }
  // Above it the fast figure is not trusted: a tenth of the paper's velocity tolerance (1e-5 rad/s).
  static constexpr double kFastErrorTolerance = 1e-6;

  // The terminal report from the fast integrator.
  TerminalReport Evaluate(std::span<const double> theta) const override { return impl_->Evaluate(theta); }
  // The run's verification: the verification pair at the case's tolerances, CVODES Adams-Moulton
  // (ft) and Runge-Kutta-Fehlberg 7(8) (ft_check); where the case asks for it ([verification] closed_loop), the closed
  // loop at tf under the case's disturbance, observer and true arm instead (SimulateClosedLoop).
  TerminalReport Verify(std::span<const double> theta) const override;
  TerminalReport Verify(std::span<const double> theta, const ReferenceOptions& options) const {
    return impl_->Verify(theta, options);
  }
  ReferenceOptions reference_options() const;

  // A sampled open-loop trajectory: by the fast integrator over [0, tf] (every step), or by the
  // reference over [0, max(horizon_s, tf)] every sample_dt. Throws std::invalid_argument on a bad theta.
  std::vector<Sample> Trajectory(std::span<const double> theta, bool reference, double horizon_s,
                                 double sample_dt) const {
    return impl_->Trajectory(theta, reference, horizon_s, sample_dt, reference_options());
  }

  // The case's [disturbance] and [observer] (Case C): true when it gives either. They are the
  // paper's arm's only (eqs. 20-22 are its joint-1 observer); LoadCase refuses them elsewhere.
  bool disturbed() const { return !case_.disturbance.empty() || case_.observer.enabled || case_.has_mismatch(); }
  // The closed loop by the reference over [0, max(horizon_s, tf)]: d1(t) of the case (or none) and,
  // when the observer is on, the observer of eqs. 20-22 at the given gain, or the case's, or the
  // rule's (c = margin a3 max|q2'| over the undisturbed trajectory). horizon_s 0: the case's
  // [simulation] horizon, else tf. Throws std::invalid_argument for a bad theta or an arm other
  // than the paper's with the observer on, std::runtime_error when the reference fails. Another
  // chain runs open loop on its (possibly mismatched) true arm with a given disturbance.
  struct ClosedLoopOptions {
    bool disturbance = true;
    bool observer = true;
    std::optional<double> gain;
    double horizon_s = 0;
    double sample_dt = 0.01;
    bool mismatch = true;  // integrate the case's true arm ([mismatch]); false: the nominal one
    // In place of the case's sections (both null: the case's): the disturbance (with `disturbance`
    // true) at joint `disturbed_joint`, and the true arm (with `mismatch` true; same links and passive
    // joints). On a chain other than the paper's arm the closed loop runs with the observer off only.
    const Disturbance* disturbance_override = nullptr;
    const ChainParams* plant_override = nullptr;
    int disturbed_joint = 1;                         // 1-based; the paper's arm takes joint 1 only (d1 of eqs. 20-22)
    ReferenceMethod method = ReferenceMethod::kBdf;  // the reference's method, at the case's tolerances
  };
  struct ClosedLoopRun {
    TerminalReport at_tf, at_horizon;  // CVODES; ft at the horizon is eq. 19 of that state
    double horizon_s = 0;
    bool disturbance = false, observer = false, mismatch = false;
    double gain = 0;                      // the observer's c (0 when off)
    std::string gain_from;                // "case file observer.gain", "given", or the rule
    double max_angle_error_after_tf = 0;  // over the samples in [tf, horizon], the largest |q_j - qd_j|
    std::vector<Sample> samples;          // every sample_dt, with d1 and the estimates
  };
  ClosedLoopRun SimulateClosedLoop(std::span<const double> theta, const ClosedLoopOptions& options) const;

 private:
  TerminalReport VerifyClosedLoop(std::span<const double> theta) const;

  Case case_;
  SimdPath tangent_path_;
  FidelityChoice fidelity_;
  std::shared_ptr<const ChainSteering> impl_;
};

}  // namespace pendubench
