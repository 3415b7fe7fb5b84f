// Benchmark suites: a TOML file naming the cases (by file or inline), seeded instance generators
// around a base case, the optimizer variants, the repetitions and one budget for all. Loaded and
// validated once; every error starts with "FILE: key: " and says what is allowed.
//
// Schema (experiments/suites/smoke.toml is a small example):
//   name = "smoke"                 required id (letters, digits, '_', '-', '.'); enters every run's seed
//   description = "..."            optional, one line for reports
//   repetitions = 3                runs per (instance, variant), >= 1; a seed-independent method
//                                  (OptimizerInfo::seed_independent) runs once per instance
//   seeds = "hashed"               run seeds: "hashed" (default; a hash of names, run_list.h) or
//                                  "numbered" (repetition + 1: seeds 1..N, as a study published them)
//   threads = 2                    default for `run --jobs`, >= 1
//   output = "results/smoke"       default for `run --out`, relative to the working directory
//   eps0 = 1e-10                   optional: overrides every case's success threshold
//   [budget]                       max_cost (rollouts, Jacobians n + 1) or max_cost_per_parameter (each
//                                  run's max_cost is it times the instance's free parameters: a budget
//                                  scaled for the dimension), and/or max_wall_s; one > 0
//   [statistics]                   targets = [1e2, ..., eps0] strictly decreasing (default: one per
//                                  decade from 1e2 down to the smallest eps0); bootstrap = 1000 (>= 1000)
//   [[cases]]                      file = "../cases/case_a.toml" (relative to the suite file) or
//                                  inline = { name = ..., model = ..., ... } (a case table); group = "..."
//   [[generators]]                 kind = "random_target" | "random_start" | "model_variation";
//                                  name (id; instances are NAME#1..NAME#N), base (a listed case's name
//                                  or a case file), instances (>= 1), seed, group, repetitions
//                                  (optional: runs of every variant on each instance, e.g. 1 when
//                                  the instances themselves are the sample; a seed-independent
//                                  method still runs once); per kind:
//       random_target:   target = "angles" (q1 = [lo, hi], q2 = [lo, hi] rad; an n-link base draws joint 1
//                        from q1 and joints 2..n from q2, its only generator) or "tip" (radius = [lo, hi]
//                        m inside the reachable annulus, direction = [lo, hi] rad measured from +y,
//                        elbow = "positive" | "negative" | "random": the sign of q2); start: the base's
//       random_start:    q1 = [lo, hi], q2 = [lo, hi] rad, at rest; target: the base's
//       model_variation: relative = 0.1: each of a1, a2, a3 times 1 + relative (2u - 1), redrawn
//                        until a1 a2 > a3^2
//       random_arm:      no base; each instance a new arm: links = [2, 6] (count, uniform), per link
//                        mass = [0.3, 2] kg, length = [0.4, 1.2] m, com = [0.3, 0.7] (the centre of
//                        mass as a fraction of the length), inertia = [0.04, 0.12] (I about the centre
//                        of mass over m L^2); passive = "one" (one passive joint, uniformly placed) |
//                        "first" | "last"; start = [-0.5, 0.5] rad per joint, move = [-0.6, 0.6] rad
//                        (target - start per joint; two links with joint 1 passive take the reachable
//                        q1); controller, fitness: tables as in a case file (default: the case file's
//                        defaults)
//                                  `pendubench instances SUITE` lists the instances resolved, and
//                                  `simulate SUITE --instance NAME#K` (solve, optimal) runs one
//   [[optimizers]]                 label (unique id), name (a registered optimizer), options = { ... }
//                                  (checked by the optimizer's factory and, for every case, by its
//                                  set-up check); start = "random" (optional, the only value: a method
//                                  that takes a start gets the seeded uniform point of the box);
//                                  optional per variant: repetitions, max_cost (its own budget) and
//                                  cases = ["case_a", ...] (the listed cases and generators it runs on),
//                                  polish = true | false (the reference polish, core/polish.h; default:
//                                  the optimizer's, on for portfolio only)
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "core/case.h"
#include "core/random.h"
#include "optimizers/options.h"

namespace pendubench {

// One problem of the suite: a listed case (instance 0) or a generated instance (1..N).
struct SuiteInstance {
  std::string group;                       // statistics are aggregated per group
  std::string family;                      // the listed case's or the generator's name
  int instance = 0;                        // 0: a listed case; k >= 1: the generator's k-th instance
  Case problem_case;                       // its name is the family for listed cases and FAMILY#k for generated ones
  std::optional<int> repetitions;          // its generator's: runs per variant on it, whatever the variant says
  std::vector<LinkParams> arm_links = {};  // a random_arm instance's links as drawn (I about the centre of mass)
};

struct OptimizerVariant {
  std::string label;      // unique in the suite; enters the seed
  std::string optimizer;  // registered name
  OptionMap options;
  bool serial_only = false;        // from the registry: at most one such run at a time per process
  bool seed_independent = false;   // from the registry: one run per instance whatever `repetitions` says
  std::optional<int> repetitions;  // the variant's own repetitions (else the suite's)
  std::optional<long> max_cost;    // the variant's own rollout budget (else the suite's)
  std::vector<std::string> cases;  // the families (listed case or generator names) it runs on; empty: all
  std::optional<bool> polish;      // the reference polish (core/polish.h); unset: the optimizer's default

  int RepetitionsIn(int suite_repetitions) const {
    return seed_independent ? 1 : repetitions.value_or(suite_repetitions);
  }
  bool RunsOn(const SuiteInstance& instance) const;
};

struct Suite {
  std::string path;                               // as given
  std::string sha256;                             // of the file's bytes
  std::map<std::string, std::string> case_files;  // each case file, as the suite names it -> SHA-256
  std::string name, description;
  std::vector<SuiteInstance> instances;
  std::vector<OptimizerVariant> variants;
  // Variants past the first file_variants were added after loading (the Python suite runner adds
  // its optimizers): their runs are numbered after the file's, so the file's runs keep their indices.
  int file_variants = 0;
  int repetitions = 1;
  // Run seeds: a hash of (suite, case, instance, label, repetition) ("hashed"), or repetition + 1
  // ("numbered": to re-run a study that published its seeds as 1..N, as the paper job does).
  bool numbered_seeds = false;
  long max_cost = 0;                // rollout cost budget per run; 0: none
  long max_cost_per_parameter = 0;  // or this times the instance's free parameters; 0: none
  double max_wall_s = 0;            // wall budget per run; 0: none
  std::optional<double> eps0;       // override of every case's eps0
  std::vector<double> targets;      // fixed-target statistics, strictly decreasing
  int bootstrap = 1000;
  std::string output;
  int threads = 1;

  // Runs of a variant on an instance: once for a seed-independent method, else the instance's
  // generator's repetitions, else the variant's, else the suite's.
  int RepetitionsOf(const OptimizerVariant& v, const SuiteInstance& instance) const {
    return instance.repetitions && !v.seed_independent ? *instance.repetitions : v.RepetitionsIn(repetitions);
  }
  // A run's rollout budget: the variant's own max_cost, else the suite's per-parameter budget times
  // the problem's dimension, else the suite's max_cost (0: none).
  long MaxCost(const OptimizerVariant& v, int dimension) const {
    if (v.max_cost) return *v.max_cost;
    return max_cost_per_parameter > 0 ? max_cost_per_parameter * dimension : max_cost;
  }
};

// The most runs a suite may expand to (instances x optimizers x repetitions), checked at load: the
// runner keeps a 32-byte entry of the run list per run in memory and runs.csv grows by about 500
// bytes per run.
inline constexpr long long kMaxSuiteRuns = 1000000;

// Reads, hashes and validates a suite file. Throws std::invalid_argument ("FILE: key: ...").
Suite LoadSuite(const std::string& path);

// SHA-256 of bytes as 64 lowercase hex digits.
std::string Sha256Hex(const std::string& bytes);

}  // namespace pendubench
