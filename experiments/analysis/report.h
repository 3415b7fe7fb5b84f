// `pendubench report DIR`: reads DIR/runs.csv, trace.csv and manifest.json and writes
//   summary.csv         tidy: one row per (group, variant): runs, instances, success rate and its
//                       95% Wilson interval, ERT to eps0 in cost and seconds with 95% bootstrap
//                       intervals, quartiles of verified ft (all runs), of tf and peak torque
//                       (successes: success_*), of verified ft among successes and how many lie in
//                       (0.9 eps0, eps0]; marginal runs and failures apart; successes and ERT at
//                       100 eps0 and eps0/100 (a success there costs up to its first trace point at
//                       the target); failures by where they ended (runs.csv ended_at: error,
//                       low_energy_basin, bound, elsewhere) and the most frequent bound
//   summary.md/.tex     the same as tables (Markdown; LaTeX booktabs, ready to \input), plus the
//                       pairwise rank-sum tests; every table states its runs and instances
//   ranksum.csv         Mann-Whitney U on verified ft between variants of a group, Holm-adjusted
//   ecdf.csv            fixed-target runtime ECDFs per group and variant: the manifest's targets
//                       below the typical starting ft (the median first trace point), COCO-style
//   convergence.csv     quartiles of the best-so-far ft against cost per group and variant
//   perf_profile.csv    Dolan-More profiles (measure: ERT per instance) per group and over "all"
//   data_profile.csv    More-Wild profiles (cost to eps0 / (n + 1) per instance and repetition)
//   figures/            PNG and PDF from experiments/plots/suite_figures.py (reads only the CSVs)
//
// The fixed-target hit of a run is the first trace point at or below the target: the trace keeps
// improvements of at least 10%, so a hit may be recorded up to one such step late.
#pragma once

#include <string>
#include <vector>

namespace pendubench {

struct ReportOptions {
  bool figures = true;
  std::string python = "/usr/bin/python3";  // needs matplotlib (the pyenv python3 on PATH has none)
  std::string script;                       // empty: $PENDUBENCH_FIGURE_SCRIPT, then next to the binary's source tree
};

struct ReportOutcome {
  std::vector<std::string> files;  // written
  std::string figures_note;        // why figures were not made, if they were not
};

// Throws std::invalid_argument when DIR lacks the run files.
ReportOutcome WriteReport(const std::string& dir, const ReportOptions& options);

// LaTeX with the specials escaped (\ & % $ # _ { } ~ ^).
std::string LatexEscape(const std::string& s);

}  // namespace pendubench
