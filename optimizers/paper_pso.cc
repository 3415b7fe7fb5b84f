#include "optimizers/paper_pso.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "optimizers/backends.h"

namespace pendubench {

const OptionFields<PaperPsoOptions>& PaperPsoOptions::Fields() {
  static const auto* fields = [] {
    auto* f = new OptionFields<PaperPsoOptions>;
    f->Add("swarm_size", &PaperPsoOptions::swarm_size, "number of particles N (ours; the paper gives none)")
        .Add("inertia", &PaperPsoOptions::inertia, "inertia weight gamma (eq. 23: 0.5)")
        .Add("c1", &PaperPsoOptions::c1, "cognitive coefficient C1 (eq. 23: 2.8)")
        .Add("c2", &PaperPsoOptions::c2, "social coefficient C2 (eq. 23: 1.3)")
        .Add("boundary", &PaperPsoOptions::boundary, "what a particle leaving the box does",
             {"clamp", "reflect", "redraw"})
        .Add("velocity_limit", &PaperPsoOptions::velocity_limit, "max |v_j| as a fraction of the box width; 0 = none")
        .Add("max_generations", &PaperPsoOptions::max_generations, "generation limit; 0 = budget only");
    return f;
  }();
  return *fields;
}

void PaperPsoOptions::Validate() const {
  const std::string who = "pso";
  Require(swarm_size >= 2, who, "swarm_size", "must be >= 2");
  Require(swarm_size <= kMaxPopulation, who, "swarm_size", "must be <= " + std::to_string(kMaxPopulation));
  Require(inertia >= 0, who, "inertia", "must be >= 0");
  Require(c1 >= 0, who, "c1", "must be >= 0");
  Require(c2 >= 0, who, "c2", "must be >= 0");
  Require(velocity_limit >= 0, who, "velocity_limit", "must be >= 0");
  Require(max_generations >= 0, who, "max_generations", "must be >= 0");
}

PaperPso::PaperPso(PaperPsoOptions options) : options_(std::move(options)) { options_.Validate(); }

SearchOutcome PaperPso::Search(Objective& objective, const RunContext& run) const {
  const int n = objective.dimension(), swarm = options_.swarm_size;
  const Bounds box = objective.bounds();
  std::mt19937_64 rng(run.seed);
  auto uniform = [&] { return Uniform01(rng()); };

  std::vector<std::vector<double>> x(swarm, std::vector<double>(n)), v(swarm, std::vector<double>(n, 0.0));
  for (auto& p : x)  // Step 1: uniform in the box, velocities zero
    for (int j = 0; j < n; ++j) p[j] = box.lower[j] + uniform() * (box.upper[j] - box.lower[j]);
  std::vector<std::vector<double>> best_x = x;
  std::vector<double> ft(swarm), best_f(swarm, Problem::kFailureFitness);
  std::vector<double> g;  // global best
  double g_f = Problem::kFailureFitness;

  long generation = 0;
  while (!objective.Stop()) {
    if (options_.max_generations > 0 && generation >= options_.max_generations)
      return SearchOutcome{Status::kStalled, "generation limit reached"};
    objective.EvaluateBatch(x, ft);  // Step 2
    ++generation;
    for (int k = 0; k < swarm; ++k) {
      if (ft[k] < best_f[k]) {
        best_f[k] = ft[k];
        best_x[k] = x[k];
      }
      if (ft[k] < g_f) {
        g_f = ft[k];
        g = x[k];
      }
    }
    if (g.empty()) return SearchOutcome{Status::kNumericalFailure, "every particle failed"};
    if (objective.Stop()) break;       // Step 3: eps0 or budget
    for (int k = 0; k < swarm; ++k) {  // eq. 18
      for (int j = 0; j < n; ++j) {
        const double r1 = uniform(), r2 = uniform();
        double vj = options_.inertia * v[k][j] + options_.c1 * r1 * (best_x[k][j] - x[k][j]) +
                    options_.c2 * r2 * (g[j] - x[k][j]);
        const double width = box.upper[j] - box.lower[j];
        if (options_.velocity_limit > 0)
          vj = std::clamp(vj, -options_.velocity_limit * width, options_.velocity_limit * width);
        double xj = x[k][j] + vj;
        if (!std::isfinite(xj)) {  // a diverged swarm: start the component afresh
          xj = box.lower[j] + uniform() * width;
          vj = 0;
        } else if (xj < box.lower[j] || xj > box.upper[j]) {
          if (options_.boundary == "clamp") {
            xj = std::clamp(xj, box.lower[j], box.upper[j]);
            vj = 0;
          } else if (options_.boundary == "reflect") {
            // Mirror at the walls (folding steps longer than the box), reverse the velocity.
            double t = std::fmod(xj - box.lower[j], 2 * width);
            if (t < 0) t += 2 * width;
            xj = t <= width ? box.lower[j] + t : box.lower[j] + 2 * width - t;
            vj = -vj;
          } else {
            xj = box.lower[j] + uniform() * width;
            vj = 0;
          }
        }
        x[k][j] = xj;
        v[k][j] = vj;
      }
    }
  }
  return SearchOutcome{Status::kBudgetExhausted, ""};
}

void RegisterPaperPso() {
  OptimizerInfo info;
  info.name = "pso";
  info.description = "the paper's inertia-weight PSO (eq. 18; gamma 0.5, C1 2.8, C2 1.3)";
  info.family = "paper";
  RegisterWithOptions<PaperPsoOptions, PaperPso>(info);
}

}  // namespace pendubench
