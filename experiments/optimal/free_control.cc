#include "experiments/optimal/free_control.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <functional>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "core/format.h"
#include "core/problem_interface.h"
#include "core/reference.h"
#include "experiments/io/files.h"

namespace pendubench {

namespace {

constexpr double kDefaultTimeGuessS = 2.0;
constexpr int kCoarseIntervals = 25;  // the straight-line guess is first solved on this mesh

// What the collocation functions take from a case: the chain, start and target states (q then q',
// the target at rest) and beta per joint.
struct CollocationInputs {
  ChainParams chain;
  std::vector<double> start, target, beta;
};

CollocationInputs InputsOf(const Case& c) {
  CollocationInputs in;
  in.chain = c.model;
  in.start = c.start_q;
  in.start.insert(in.start.end(), c.start_dq.begin(), c.start_dq.end());
  in.target = c.target_q;
  in.target.resize(2 * c.target_q.size(), 0.0);  // rest at qd (eq. 8)
  in.beta = c.beta;
  return in;
}

// The 2N problem's guess: the N solution's own interpolants on the finer grid.
std::vector<double> Refine(const HermiteSimpson& coarse, const std::vector<double>& z, const HermiteSimpson& fine) {
  const double end = std::nextafter(coarse.tf(z.data()), 0.0);
  return fine.Pack([&](double t, double* x) { coarse.StateAt(z.data(), t, x); },
                   std::function<void(double, double*)>([&](double t, double* u) {
                     for (int j = 0; j < coarse.controls(); ++j) u[j] = coarse.Torque(z.data(), std::min(t, end), j);
                   }),
                   coarse.tf(z.data()));
}

}  // namespace

void FreeControlRequest::Validate() const {
  if (intervals < 2 || intervals > 5000) throw std::invalid_argument("intervals: must lie in [2, 5000]");
  if (max_intervals < 2 || max_intervals > 5000) throw std::invalid_argument("max_intervals: must lie in [2, 5000]");
  if (!(tf_s >= 0 && tf_s <= kMaxTimeS))
    throw std::invalid_argument("tf: must be a finite number >= 0 and <= " + FormatNumber(kMaxTimeS) + " s, got " +
                                FormatNumber(tf_s));
  if (!(umax_nm >= 0 && umax_nm <= kMaxTorqueNm))
    throw std::invalid_argument("umax: must be a finite number >= 0 and <= " + FormatNumber(kMaxTorqueNm) +
                                " N m, got " + FormatNumber(umax_nm));
  if (!(time_regularisation >= 0 && time_regularisation <= 1))
    throw std::invalid_argument("regularisation: must be a number in [0, 1], got " + FormatNumber(time_regularisation));
  if (hessian != "auto" && hessian != "staged" && hessian != "differenced" && hessian != "limited-memory")
    throw std::invalid_argument("hessian: '" + hessian + "'; allowed: auto, staged, differenced, limited-memory");
  if (objective == CollocationObjective::kTime && !(umax_nm > 0))
    throw std::invalid_argument("umax: the time objective needs a torque bound (the minimum time is zero without one)");
  if (objective != CollocationObjective::kTime && !(tf_s > 0) && !fourier_theta)
    throw std::invalid_argument(std::string("tf: the ") + ToString(objective) +
                                " objective needs a final time (or a Fourier start whose period it takes)");
}

FreeControlResult SolveFreeControl(const Case& c, const FreeControlRequest& request) {
  request.Validate();
  const auto started = std::chrono::steady_clock::now();
  const CollocationInputs in = InputsOf(c);
  std::optional<JointHarmonics<double>> fourier;
  if (request.fourier_theta) {
    if (static_cast<int>(request.fourier_theta->size()) != c.layout.num_free())
      throw std::invalid_argument("fourier_theta: " + std::to_string(request.fourier_theta->size()) +
                                  " values, the case has " + std::to_string(c.layout.num_free()) + " free parameters");
    fourier = c.layout.ExpandJoints(request.fourier_theta->data());
  }
  CollocationSpec spec;
  spec.intervals = request.intervals;
  spec.objective = request.objective;
  if (request.umax_nm > 0) spec.umax_nm = request.umax_nm;
  spec.tf_s = request.tf_s > 0 ? request.tf_s
              : fourier        ? 2 * M_PI / fourier->joint[0].w  // the warm start's own period
                               : kDefaultTimeGuessS;
  if (spec.objective == CollocationObjective::kTime) spec.tf_max_s = std::max(spec.tf_max_s, 4 * spec.tf_s);
  spec.start = in.start;
  spec.target = in.target;
  // The time objective's continuation: w = 0.1, 0.05, 0.02, 0.01, ... down to the requested weight.
  std::vector<double> weights;
  if (spec.objective == CollocationObjective::kTime && request.time_regularisation > 0) {
    const double floor = std::min(request.time_regularisation, FreeControlRequest::kRegularisationStart);
    // 10, 5, 2 over a power of ten: each the double nearest its decimal (0.02, not 0.1 * 0.2).
    for (double power = 10 / FreeControlRequest::kRegularisationStart; 10 / power > floor * (1 + 1e-9); power *= 10)
      for (double mantissa : {10.0, 5.0, 2.0})
        if (mantissa / power > floor * (1 + 1e-9)) weights.push_back(mantissa / power);
    weights.push_back(floor);
    spec.effort_weight = weights.front();
  }
  HermiteSimpson transcription = ChainTranscription(in.chain, spec);

  // Newton steps from a feasible Fourier trajectory stay near it; L-BFGS from there can climb to a
  // worse local optimum. From the straight line Newton can land on a spurious high-effort one.
  CollocationSolverOptions solver, near;
  solver.print_level = near.print_level = request.print ? 5 : 0;
  near.hessian = request.hessian == "auto" ? "differenced" : request.hessian;
  solver.hessian = request.hessian != "auto" ? request.hessian : fourier ? "differenced" : "staged";
  std::vector<double> guess;
  std::string guess_name;
  if (fourier) {
    guess = ChainFourierGuess(in.chain, transcription, *fourier, spec.tf_s);
    guess_name = request.fourier_name;
  } else if (spec.intervals > kCoarseIntervals) {
    // From the straight line, L-BFGS needs hundreds of iterations at fine meshes: solve a coarse
    // mesh first and start from its interpolants.
    CollocationSpec coarse_spec = spec;
    coarse_spec.intervals = kCoarseIntervals;
    const HermiteSimpson coarse = ChainTranscription(in.chain, coarse_spec);
    const CollocationSolution first =
        SolveCollocation(coarse, ChainStraightLineGuess(in.chain, coarse, spec.tf_s), solver);
    guess = Refine(coarse, first.z, transcription);
    guess_name = "straight_line, solved on " + std::to_string(kCoarseIntervals) + " intervals first";
  } else {
    guess = ChainStraightLineGuess(in.chain, transcription, spec.tf_s);
    guess_name = "straight_line";
  }
  CollocationSolution sol = SolveCollocation(transcription, guess, solver);
  std::string hessian_used = solver.hessian;
  std::optional<TimeRegularisation> regularisation;
  if (!weights.empty()) {
    // Each weight from the last one's optimum; then the plain minimum time from the final one, to
    // measure what the regularisation costs in tf.
    TimeRegularisation r;
    r.weights = {weights.front()};
    r.stopped = "floor";
    auto zigzags = [&](const HermiteSimpson& t, const std::vector<double>& z) {
      for (int j = 0; j < t.controls(); ++j)
        if (t.NodeReversals(z.data(), j, FreeControlRequest::kReversalStep * spec.umax_nm) >
            FreeControlRequest::kMaxReversals)
          return true;
      return false;
    };
    for (size_t i = 1; i < weights.size(); ++i) {
      CollocationSpec next = transcription.spec();
      next.effort_weight = weights[i];
      const HermiteSimpson candidate = ChainTranscription(in.chain, next);
      const CollocationSolution trial = SolveCollocation(candidate, sol.z, near);
      r.weights.push_back(weights[i]);
      if (!trial.converged || zigzags(candidate, trial.z)) {
        r.stopped = std::string(trial.converged ? "zigzag" : "not converged") + " at " + FormatNumber(weights[i]);
        break;
      }
      transcription = candidate;
      sol = trial;
      hessian_used = near.hessian;
    }
    r.effort_weight = transcription.spec().effort_weight;
    CollocationSpec plain = transcription.spec();
    plain.effort_weight = 0;
    const HermiteSimpson unregularised = ChainTranscription(in.chain, plain);
    r.unregularised = SolveCollocation(unregularised, sol.z, near);
    r.unregularised_tf_s = unregularised.tf(r.unregularised.z.data());
    for (int j = 0; j < unregularised.controls(); ++j)
      r.unregularised_sign_changes =
          std::max(r.unregularised_sign_changes, unregularised.NodeSignChanges(r.unregularised.z.data(), j));
    r.regularised_tf_s = transcription.tf(sol.z.data());
    r.relative_tf_difference = (r.regularised_tf_s - r.unregularised_tf_s) / r.unregularised_tf_s;
    // No singular arc to smooth (a plain bang-bang torque): the unregularised optimum is reported.
    if (r.unregularised.converged && !zigzags(unregularised, r.unregularised.z)) {
      transcription = unregularised;
      sol = r.unregularised;
      r.effort_weight = 0;
      r.stopped = "unregularised does not zigzag";
    }
    regularisation = std::move(r);
  }
  // Mesh refinement: the 2N solve is the mesh check of the N solution; when the N solution's
  // torques miss eps0 in the CVODES check even after the polish, the 2N solution is checked in its
  // place.
  std::vector<int> tried;
  HermiteSimpson fine = transcription;
  CollocationSolution mesh;
  CollocationCheck check;
  CollocationPolish polish;
  bool polished = false;
  bool success = false, marginal = false;
  while (true) {
    CollocationSpec fine_spec = transcription.spec();
    fine_spec.intervals = 2 * transcription.intervals();
    fine = ChainTranscription(in.chain, fine_spec);
    mesh = SolveCollocation(fine, Refine(transcription, sol.z, fine), near);
    check = VerifyChainCollocation(in.chain, transcription, sol.z, in.beta, 0.005, ReferenceOptions{});
    polish = CollocationPolish{};
    polish.z = sol.z;
    polish.ft_before = polish.ft_after = check.report.ft;
    polished = false;
    Verdict verdict = Judge(check.report, c.eps0);  // both reference figures, as for every run
    if (sol.converged && verdict != Verdict::kSuccess && request.polish) {
      CollocationPolishOptions polish_options;
      polish_options.target_ft = FreeControlResult::kPolishTarget * c.eps0;
      polish = PolishChainCollocation(in.chain, transcription, sol.z, in.beta, polish_options);
      polished = true;
      check = VerifyChainCollocation(in.chain, transcription, polish.z, in.beta, 0.005, ReferenceOptions{});
      verdict = Judge(check.report, c.eps0);
    }
    success = sol.converged && verdict == Verdict::kSuccess;
    marginal = sol.converged && verdict == Verdict::kMarginal;
    tried.push_back(transcription.intervals());
    if (success || !mesh.converged || fine.intervals() > request.max_intervals) break;
    transcription = fine;
    sol = mesh;
    hessian_used = near.hessian;
  }
  const double difference = std::abs(mesh.objective - sol.objective) / std::max(std::abs(sol.objective), 1e-300);
  const bool feasible_only = spec.objective == CollocationObjective::kFeasible;
  std::vector<std::string> names;
  for (int joint : in.chain.active()) names.push_back("tau" + std::to_string(joint) + "_nm");
  return FreeControlResult{.transcription = transcription,
                           .solution = sol,
                           .mesh_transcription = fine,
                           .mesh = mesh,
                           .intervals_tried = tried,
                           .mesh_difference = difference,
                           .mesh_agrees = sol.converged && mesh.converged &&
                                          (feasible_only || difference <= FreeControlResult::kMeshTolerance),
                           .polish = polish,
                           .polished = polished,
                           .regularisation = regularisation,
                           .check = check,
                           .success = success,
                           .marginal = marginal,
                           .hessian_used = hessian_used,
                           .guess = guess_name,
                           .control_names = names,
                           .wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count()};
}

std::string FreeControlResult::ControlsCsv() const {
  const HermiteSimpson& t = transcription;
  const std::vector<double>& z = torque_z();
  std::ostringstream s;
  s << "# interpolation: " << HermiteSimpson::kInterpolation
    << " (on each interval the quadratic through u at its knots and midpoint; zero from tf on)\n";
  s << "t_s";
  for (const std::string& name : control_names) s << "," << name;
  s << ",node\n";
  const double h = t.tf(z.data()) / t.intervals();
  for (int k = 0; k <= t.intervals(); ++k) {
    s << FormatNumber(k * h);
    for (int j = 0; j < t.controls(); ++j) s << "," << FormatNumber(z[t.torque_index(k, j)]);
    s << ",knot\n";
    if (k < t.intervals()) {
      s << FormatNumber((k + 0.5) * h);
      for (int j = 0; j < t.controls(); ++j) s << "," << FormatNumber(z[t.midpoint_torque_index(k, j)]);
      s << ",midpoint\n";
    }
  }
  return s.str();
}

nlohmann::json FreeControlResult::Json(const Case& c, const FreeControlRequest& request) const {
  const double umax = transcription.spec().umax_nm;
  const std::vector<double>& z = torque_z();
  nlohmann::json j;
  j["case"] = c.name;
  j["links"] = c.model.links;
  j["active_joints"] = c.model.active();
  j["objective"] = ToString(request.objective);
  j["intervals"] = transcription.intervals();
  j["intervals_tried"] = intervals_tried;
  j["interpolation"] = HermiteSimpson::kInterpolation;
  j["tf_s"] = transcription.tf(z.data());
  j["umax_nm"] = std::isfinite(umax) ? nlohmann::json(umax) : nlohmann::json(nullptr);
  j["guess"] = guess;
  j["objective_value"] = solution.objective;
  j["effort"] = transcription.Effort(z.data());
  j["peak_torque_nm"] = transcription.PeakTorque(z.data());
  // Chattering: per control, the node sequence's total variation and sign changes.
  nlohmann::json variation = nlohmann::json::array(), changes = nlohmann::json::array();
  for (int a = 0; a < transcription.controls(); ++a) {
    variation.push_back(transcription.NodeVariation(z.data(), a));
    changes.push_back(transcription.NodeSignChanges(z.data(), a));
  }
  j["torque_node_variation_nm"] = variation;
  j["torque_sign_changes"] = changes;
  if (std::isfinite(umax)) {
    nlohmann::json reversals = nlohmann::json::array();
    for (int a = 0; a < transcription.controls(); ++a)
      reversals.push_back(transcription.NodeReversals(z.data(), a, FreeControlRequest::kReversalStep * umax));
    j["torque_reversals"] = reversals;  // turns of the node sequence by more than 1% of umax each way
  }
  j["ipopt"] = {{"status", solution.status},         {"hessian", hessian_used},
                {"converged", solution.converged},   {"iterations", solution.iterations},
                {"max_defect", solution.max_defect}, {"wall_s", solution.wall_s}};
  if (regularisation) {
    const TimeRegularisation& r = *regularisation;
    j["regularisation"] = {{"effort_weight", r.effort_weight},
                           {"continuation", r.weights},
                           {"stopped", r.stopped},
                           {"regularised_tf_s", r.regularised_tf_s},
                           {"unregularised_tf_s", r.unregularised_tf_s},
                           {"unregularised_status", r.unregularised.status},
                           {"unregularised_converged", r.unregularised.converged},
                           {"unregularised_sign_changes", r.unregularised_sign_changes},
                           {"relative_tf_difference", r.relative_tf_difference}};
  } else {
    j["regularisation"] = nullptr;
  }
  j["mesh"] = {{"intervals", mesh_transcription.intervals()},  {"objective_value", mesh.objective},
               {"tf_s", mesh_transcription.tf(mesh.z.data())}, {"status", mesh.status},
               {"relative_difference", mesh_difference},       {"agrees", mesh_agrees}};
  j["polish"] = {{"applied", polished},
                 {"steps", polish.steps},
                 {"reference_runs", polish.reference_runs},
                 {"ft_before", polish.ft_before},
                 {"ft_after", polish.ft_after},
                 {"max_change_nm", polish.max_change_nm},
                 {"tf_change_s", polish.tf_change_s},
                 {"stopped", polished ? nlohmann::json(polish.stopped) : nlohmann::json(nullptr)}};
  j["verified"] = ReportJson(check.report);
  j["verified"]["ft_check"] = check.report.ft_check;
  j["verified"]["check_method"] = "adams";
  j["eps0"] = c.eps0;
  j["success"] = success;
  j["marginal"] = marginal;
  j["wall_s"] = wall_s;
  return j;
}

}  // namespace pendubench
