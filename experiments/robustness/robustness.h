// `pendubench robustness`: the spec file (which solutions, the mismatch, the disturbance families,
// the observer settings), its expansion into closed loops (solution x setting x sample), one closed
// loop's row of samples.csv, and the study folder (samples.csv, summary.csv/.md/.tex,
// manifest.json) written in parallel, deterministically for a seed and resumably.
#pragma once

#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/case.h"

namespace pendubench {

// One [[disturbances]] entry: a family of joint disturbances d(t), one per magnitude.
struct DisturbanceFamily {
  std::string family;              // none, constant, sinusoid, noise, impulse
  std::vector<double> magnitudes;  // N m: the level, amplitude, rms or pulse height
  int joint = 1;                   // 1-based
  double frequency_rad_s = 0;      // sinusoid
  double phase_rad = 0;            // sinusoid
  double cutoff_rad_s = 0;         // noise: components at cutoff k / K, k = 1..K
  int components = 32;             // noise: K
  double time_s = 0, width_s = 0;  // impulse: a rectangular pulse on [time_s, time_s + width_s)
};

// A solution to study: a case and its decision vector.
struct RobustSolution {
  std::string id;         // unique in the study: CASE/LABEL/REPETITION for a runs folder's run
  std::string optimizer;  // as the run or the solution file names it ("" when unknown)
  std::string source;     // the runs.csv row or the solution file it came from
  Case problem_case;
  std::vector<double> theta;
  // A chain other than the paper's arm: its links as the case file gives them ([[model.links]]), with
  // I about the centre of mass; ChainFromLinks of them is the case's model. Empty for the paper's arm
  // and when the spec has no mismatch.
  std::vector<LinkParams> links;
};

// One setting: a disturbance family at one magnitude, the observer off or on at one gain.
struct RobustSetting {
  int family = 0;  // index into RobustnessSpec::disturbances
  double magnitude = 0;
  bool observer = false;
  double gain = 0;  // observer on: 0 for the rule's gain, else c
  std::string label;
};

struct RobustnessSpec {
  std::string path, sha256;
  std::vector<RobustSolution> solutions;
  int samples = 200;
  uint64_t seed = 1;
  double horizon_s = 10;
  double sample_dt_s = 0.01;  // the grid max_angle_error_after_tf is taken on
  double relative = 0;        // [mismatch] relative: each inertia coefficient within +-relative
  std::vector<DisturbanceFamily> disturbances;
  std::vector<bool> observers;  // off, on
  std::vector<double> gains;    // 0: the rule's
  std::vector<RobustSetting> settings;
  bool any_paper_arm = false;  // some solution is on the paper's arm (columns r_a1..r_a3)
  int widest_chain = 0;        // links of the widest other chain (columns r_m1, r_L1, r_Lc1, r_I1, ...)
  long loops() const { return static_cast<long>(solutions.size()) * settings.size() * samples; }
};

// Reads and validates a spec file, loading every solution. Throws InputError "FILE: key: ..." (exit
// code 2) for anything wrong, including observer "on" with a solution whose arm is not the paper's.
RobustnessSpec LoadRobustnessSpec(const std::string& path);

// The parameters a mismatch draws for a case: the paper's arm's lumped a1, a2, a3; another chain's
// m, L, Lc and I (about the centre of mass) of each link, "m1", "L1", "Lc1", "I1", "m2", ...
std::vector<std::string> MismatchNames(const RobustSolution& s);
// The mismatch columns of samples.csv (without the "r_" prefix): a1..a3 if any solution is on the
// paper's arm, then the link parameters up to the widest other chain.
std::vector<std::string> MismatchColumns(const RobustnessSpec& spec);
// The relative errors of (solution, sample), uniform in [-relative, relative], one per MismatchNames.
std::vector<double> DrawMismatch(const RobustnessSpec& spec, int solution, int sample);
// The true arm of a solution for those relative errors. Throws std::invalid_argument for a link
// that becomes invalid (ChainFromLinks, ValidateModel).
ChainParams TrueArm(const RobustSolution& s, const std::vector<double>& r);
// The disturbance of (solution, setting, sample): noise phases are seeded by (solution, family, sample).
Disturbance MakeDisturbance(const RobustnessSpec& spec, int solution, const RobustSetting& setting, int sample);

struct RobustnessOptions {
  std::string out;
  int jobs = 1;
  bool resume = false, quiet = false;
  long max_loops = 0;  // > 0: stop after this many closed loops, the folder left to --resume
  std::string command;
  const std::atomic<bool>* stop = nullptr;  // set (Ctrl-C): no new closed loop starts; the folder is left to --resume
};
// The "## Robustness folders" section of docs/file-formats.md (`pendubench formats` prints it).
std::string RobustnessFormatsMarkdown();

// Runs the study into options.out. Returns the closed loops still missing (0 when complete).
long RunRobustness(const RobustnessSpec& spec, const RobustnessOptions& options);

}  // namespace pendubench
