// The bridge to pagmo 2: a user-defined problem whose fitness goes through the Objective, and the
// evolve loop every pagmo algorithm shares. The loop evaluates the initial population itself, as one
// Objective::EvaluateBatch (in parallel over the pool), then calls evolve one generation at a time
// and looks at objective.Stop() between generations, so a run overshoots its budget by at most one
// population. pagmo 2.18 gives cmaes, xnes, de, sade, de1220 and pso no batch-evaluator hook, so the
// evaluations inside a generation go one by one through Objective::Evaluate, in pagmo's own order:
// deterministic whatever the thread count.
//
// pagmo 2.18's pso cannot be run that way: its memory flag keeps only the velocities, and each evolve
// call restarts every particle at its personal best (what the previous call left in the population),
// which is a different algorithm. For it the loop makes one long evolve call and the UDP ends it by
// throwing before the first evaluation past a stop (budget, target, generation or stall limit); a
// generation is exactly one evaluation per particle, so the limits are counted in evaluations.
//
// Only optimizers/pagmo_*.cc include this header (pagmo is a private dependency of the library).
#pragma once

#include <functional>
#include <string>
#include <utility>

#include <pagmo/algorithm.hpp>
#include <pagmo/types.hpp>

#include "optimizers/optimizer.h"

namespace pendubench {

// A pagmo UDP that evaluates through an Objective it does not own. pagmo copies UDPs, so it holds a
// pointer; every copy counts into the same Objective. Failed evaluations come back as
// Problem::kFailureFitness, never NaN, so pagmo's comparisons stay well defined.
class ObjectiveUdp {
 public:
  ObjectiveUdp() = default;  // pagmo requires a default-constructible UDP
  // should_stop (may be null): asked before each evaluation; true ends the evolve call by throwing
  // StopEvolve.
  explicit ObjectiveUdp(Objective* objective, const std::function<bool()>* should_stop = nullptr)
      : objective_(objective), should_stop_(should_stop) {}
  pagmo::vector_double fitness(const pagmo::vector_double& x) const;
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const;
  std::string get_name() const { return "pendubench objective"; }

 private:
  Objective* objective_ = nullptr;
  const std::function<bool()>* should_stop_ = nullptr;
};

// Thrown by ObjectiveUdp to end a long evolve call; caught by RunPagmo.
struct StopEvolve {};

// What the shared loop needs besides the algorithm.
struct PagmoRunSpec {
  std::string name;            // the registered name, for messages
  int population_size = 20;    // individuals evaluated per generation
  long max_generations = 0;    // 0: only the budget and the target stop the run
  long stall_generations = 0;  // stop (stalled) after this many generations without a better best; 0: never
  // One long evolve call ended from the UDP, for algorithms whose state does not survive between
  // calls (pagmo 2.18's pso); the maker then gets the generation count to build the algorithm with.
  bool single_call = false;
};

// Builds the algorithm seeded with `seed`, running `generations` generations per evolve call (1,
// except in single_call mode).
using PagmoAlgorithmMaker = std::function<pagmo::algorithm(unsigned seed, unsigned generations)>;

// The shared search loop of every pagmo algorithm. Seeds: one std::mt19937_64 from run.seed gives
// the initial population (Uniform01 draws in the box), the algorithm's seed and the population's
// seed. pagmo exceptions become kBackendError with pagmo's message.
SearchOutcome SearchPagmo(Objective& objective, const RunContext& run, const PagmoRunSpec& spec,
                          const PagmoAlgorithmMaker& make);

}  // namespace pendubench
