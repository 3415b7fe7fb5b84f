#include "experiments/analysis/report.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>

#include "core/problem.h"
#include "experiments/analysis/statistics.h"
#include "experiments/io/files.h"
#include "experiments/record/csv.h"
#include "experiments/record/run_record.h"

namespace pendubench {
namespace {

namespace fs = std::filesystem;

using RunRecord = RecordedRun;

// CSV cells: empty where there is no value.
std::string CsvNumber(double v) { return std::isnan(v) ? "" : FormatNumber(v); }

// Markdown and LaTeX cells: a dash where there is no value.
std::string Shown(double v, NumberStyle style, int precision) {
  return std::isnan(v) ? "-" : FormatNumber(v, style, precision);
}

// The summaries' other targets besides eps0, as factors of it: a looser and a tighter one.
struct OtherTarget {
  double factor;
  const char* name;  // CSV column suffix
  const char* shown;
};
constexpr OtherTarget kOtherTargets[] = {{100, "100eps0", "100 eps0"}, {0.01, "eps0_100", "eps0/100"}};

// The failure kinds of EndedAt, in table order ("bound:NAMES" counts as "bound").
constexpr const char* kEndings[] = {"error", "low_energy_basin", "bound", "elsewhere"};

std::string EndingKind(const std::string& ended_at) { return ended_at.rfind("bound:", 0) == 0 ? "bound" : ended_at; }

struct Cell {  // one (group, variant)
  std::string group, label, optimizer;
  std::vector<const RunRecord*> runs;
  bool seed_independent = false;  // the manifest says so: one run per instance, no repetitions
};

// The mark of a seed-independent variant in the tables, and what it means.
constexpr const char* kOneRunMark = " (1 run per instance)";

std::string FindScript(const ReportOptions& o) {
  if (!o.script.empty()) return o.script;
  if (const char* env = std::getenv("PENDUBENCH_FIGURE_SCRIPT")) return env;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  std::vector<fs::path> candidates;
  if (!ec)
    for (fs::path p = exe.parent_path(); !p.empty() && p != p.root_path(); p = p.parent_path())
      candidates.push_back(p / "experiments/plots/suite_figures.py");
  candidates.push_back(fs::current_path() / "experiments/plots/suite_figures.py");
  for (const fs::path& c : candidates)
    if (fs::is_regular_file(c)) return c.string();
  return "";
}

}  // namespace

std::string LatexEscape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '\\': out += "\\textbackslash{}"; break;
      case '&':
      case '%':
      case '$':
      case '#':
      case '_':
      case '{':
      case '}':
        out += '\\';
        out += c;
        break;
      case '~': out += "\\textasciitilde{}"; break;
      case '^': out += "\\textasciicircum{}"; break;
      default: out += c;
    }
  }
  return out;
}

namespace {

// The state of one report, filled step by step: the run files, then the cells, then the numbers the
// tables share.
struct ReportJob {
  struct Stats {
    int n = 0, successes = 0, marginal = 0, failures = 0, instances = 0, errors = 0;
    int fast_untrusted = 0;  // best points where the fast integrator's error check failed
    Interval wilson;
    double ert_cost = kInf, ert_s = kInf;
    Interval ert_cost_ci, ert_s_ci;
    Quartiles ft, tf, peak;              // verified ft over all runs; tf and peak torque over successes
    Quartiles success_ft;                // verified ft among successes
    int near_eps0 = 0;                   // successes with verified ft in (0.9 eps0, eps0]
    std::map<std::string, int> endings;  // failures per kind of kEndings
    std::string top_bound;               // the most frequent bound:NAMES among failures, and how often
    int top_bound_n = 0;
    int other_successes[2] = {0, 0};  // at kOtherTargets
    double other_ert_cost[2] = {kInf, kInf};
  };
  struct Test {
    std::string group, a, b;
    size_t na, nb;
    RankSum r;
    double p_holm;
  };

  fs::path dir;
  std::string dir_text;
  ReportOptions options;
  nlohmann::json manifest;
  std::vector<RunRecord> runs;
  std::map<int, std::vector<std::pair<double, double>>> trace;  // run -> (cost, ft)
  std::vector<double> targets;
  int draws = 1000;
  std::string suite_name;
  std::vector<std::string> groups, labels;  // in run-list order
  std::vector<Cell> cells;
  std::vector<double> cost_grid;
  std::vector<Stats> stats;  // one per cell
  std::vector<Test> tests;
  bool has_check = false;  // runs.csv has the reference's second figure (verified_ft_check)
  ReportOutcome outcome;

  void Write(const std::string& name, const std::string& content) {
    WriteFileAtomic((dir / name).string(), content);
    outcome.files.push_back((dir / name).string());
  }

  void ReadRunFiles();
  void ArrangeCells();
  void WriteSummaryCsv();
  void WriteRankSums();
  void WriteEcdfAndConvergence();
  void WriteProfiles();
  void WriteTables();
  void MakeFigures();
};

void ReportJob::ReadRunFiles() {
  for (const char* f : {"runs.csv", "trace.csv", "manifest.json"})
    if (!fs::is_regular_file(dir / f))
      throw std::invalid_argument("report: " + (dir / f).string() + ": missing (run `pendubench run SUITE --out " +
                                  dir_text + "` first)");
  {
    std::ifstream in(dir / "manifest.json");
    try {
      manifest = nlohmann::json::parse(in);
    } catch (const std::exception& e) {
      throw std::invalid_argument("report: " + (dir / "manifest.json").string() + ": " + e.what());
    }
  }
  runs = ReadRunRecords((dir / "runs.csv").string());
  has_check = HasCheckFigure((dir / "runs.csv").string());
  const CsvTable trace_csv = ReadCsv((dir / "trace.csv").string());
  for (const auto& r : trace_csv.rows)
    trace[std::stoi(r[0])].push_back({ParseCsvNumber(r[3], 0), ParseCsvNumber(r[4], kInf)});

  targets = manifest.value("targets", std::vector<double>{});
  if (targets.empty()) targets = {1e2, 1e-10};
  // COCO-style: only the targets below the typical starting ft (the median first trace point), so
  // that a runtime ECDF does not start at the share of targets every run meets at once.
  std::vector<double> first;
  for (const auto& [run, tr] : trace)
    if (!tr.empty()) first.push_back(tr.front().second);
  const Quartiles start = ComputeQuartiles(first);
  if (start.n > 0) {
    std::vector<double> below;
    for (double t : targets)
      if (t < start.median) below.push_back(t);
    if (!below.empty()) targets = below;
  }
  draws = std::max(1000, manifest.value("bootstrap", 1000));
  suite_name = manifest.value("/suite/name"_json_pointer, std::string("?"));
}

void ReportJob::ArrangeCells() {
  std::map<std::string, std::string> optimizer_of;
  std::set<std::string> seed_independent;
  for (const auto& v : manifest.value("variants", nlohmann::json::array()))
    if (v.is_object() && v.value("seed_independent", false)) seed_independent.insert(v.value("label", std::string()));
  for (const RunRecord& r : runs) {
    if (std::find(groups.begin(), groups.end(), r.group) == groups.end()) groups.push_back(r.group);
    if (std::find(labels.begin(), labels.end(), r.label) == labels.end()) labels.push_back(r.label);
    optimizer_of[r.label] = r.optimizer;
  }
  for (const auto& g : groups)
    for (const auto& l : labels) {
      Cell c{g, l, optimizer_of[l], {}, seed_independent.count(l) > 0};
      for (const RunRecord& r : runs)
        if (r.group == g && r.label == l) c.runs.push_back(&r);
      if (!c.runs.empty()) cells.push_back(c);
    }
  double max_cost = 1;
  for (const RunRecord& r : runs) max_cost = std::max(max_cost, r.cost);
  cost_grid = LogGrid(1, max_cost, 60);
}

// The cost at the first trace point at or below target (fast ft); kInf if none.
double FirstHit(const std::vector<std::pair<double, double>>& trace, double target) {
  for (const auto& [cost, ft] : trace)
    if (ft <= target) return cost;
  return kInf;
}

// A run's verified success at another target: both reference figures at or below it.
bool SucceedsAt(const RunRecord& r, double target) {
  return Judge(r.verified_ft, r.verified_ft_check, target) == Verdict::kSuccess;
}

// summary.csv and the per-cell numbers the tables reuse.
void ReportJob::WriteSummaryCsv() {
  std::ostringstream csv;
  csv << "group,label,optimizer,instances,runs,successes,errors,success_rate,success_lo95,success_hi95,ert_cost,"
         "ert_cost_lo95,ert_cost_hi95,ert_s,ert_s_lo95,ert_s_hi95,verified_ft_q1,verified_ft_median,verified_ft_q3,"
         "success_tf_s_q1,success_tf_s_median,success_tf_s_q3,success_peak_torque_nm_q1,success_peak_torque_nm_median,"
         "success_peak_torque_nm_q3,marginal,failures,success_verified_ft_q1,success_verified_ft_median,"
         "success_verified_ft_q3,successes_near_eps0";
  for (const OtherTarget& t : kOtherTargets) csv << ",successes_" << t.name << ",ert_cost_" << t.name;
  for (const char* e : kEndings) csv << ",ended_" << e;
  csv << ",ended_bound_most,fast_untrusted,seed_independent\n";
  for (const Cell& c : cells) {
    Stats s;
    std::vector<double> cost, wall, ft, tf, peak, success_ft;
    std::vector<bool> succ;
    std::vector<double> other_cost[2];
    std::vector<bool> other_succ[2];
    std::set<std::string> problems;
    std::map<std::string, int> bounds;
    for (const RunRecord* r : c.runs) {
      cost.push_back(r->cost);
      wall.push_back(r->wall_s);
      succ.push_back(r->success);
      ft.push_back(r->verified_ft);
      if (r->success) {
        tf.push_back(r->tf_s);
        peak.push_back(r->peak_nm);
        success_ft.push_back(r->verified_ft);
        s.near_eps0 += r->verified_ft > 0.9 * r->eps0;
      }
      problems.insert(r->problem());
      s.successes += r->success;
      s.marginal += r->marginal;
      s.errors += r->error();
      s.fast_untrusted += r->fast_error > SteeringProblem::kFastErrorTolerance;
      if (!r->success && !r->marginal) {
        ++s.failures;
        const std::string kind = r->error() ? "error" : r->ended_at.empty() ? "" : EndingKind(r->ended_at);
        if (!kind.empty()) ++s.endings[kind];
        if (kind == "bound") ++bounds[r->ended_at];
      }
      for (int k = 0; k < 2; ++k) {
        const double target = kOtherTargets[k].factor * r->eps0;
        const bool ok = SucceedsAt(*r, target);
        // A success pays up to its first recorded hit (at most one 10% trace step late), else all.
        const double hit = ok ? FirstHit(trace[r->run], target) : kInf;
        other_succ[k].push_back(ok);
        other_cost[k].push_back(std::min(hit, r->cost));
        s.other_successes[k] += ok;
      }
    }
    for (const auto& [name, n] : bounds)
      if (n > s.top_bound_n) s.top_bound = name, s.top_bound_n = n;
    s.n = static_cast<int>(c.runs.size());
    s.instances = static_cast<int>(problems.size());
    s.wilson = WilsonInterval(s.successes, s.n);
    s.ert_cost = Ert(cost, succ);
    s.ert_s = Ert(wall, succ);
    s.ert_cost_ci = BootstrapErt(cost, succ, draws, HashStrings({c.group, c.label, "cost"}));
    s.ert_s_ci = BootstrapErt(wall, succ, draws, HashStrings({c.group, c.label, "wall"}));
    for (int k = 0; k < 2; ++k) s.other_ert_cost[k] = Ert(other_cost[k], other_succ[k]);
    s.ft = ComputeQuartiles(ft);
    s.tf = ComputeQuartiles(tf);
    s.peak = ComputeQuartiles(peak);
    s.success_ft = ComputeQuartiles(success_ft);
    stats.push_back(s);
    auto q = [](const Quartiles& x) {
      return x.n ? CsvNumber(x.q1) + ',' + CsvNumber(x.median) + ',' + CsvNumber(x.q3) : std::string(",,");
    };
    csv << CsvField(c.group) << ',' << CsvField(c.label) << ',' << CsvField(c.optimizer) << ',' << s.instances << ','
        << s.n << ',' << s.successes << ',' << s.errors << ',' << CsvNumber(double(s.successes) / s.n) << ','
        << CsvNumber(s.wilson.lo) << ',' << CsvNumber(s.wilson.hi) << ',' << CsvNumber(s.ert_cost) << ','
        << CsvNumber(s.ert_cost_ci.lo) << ',' << CsvNumber(s.ert_cost_ci.hi) << ',' << CsvNumber(s.ert_s) << ','
        << CsvNumber(s.ert_s_ci.lo) << ',' << CsvNumber(s.ert_s_ci.hi) << ',' << q(s.ft) << ',' << q(s.tf) << ','
        << q(s.peak) << ',' << s.marginal << ',' << s.failures << ',' << q(s.success_ft) << ',' << s.near_eps0;
    for (int k = 0; k < 2; ++k) csv << ',' << s.other_successes[k] << ',' << CsvNumber(s.other_ert_cost[k]);
    for (const char* e : kEndings) csv << ',' << (s.endings.count(e) ? s.endings.at(e) : 0);
    csv << ',' << CsvField(s.top_bound) << ',' << s.fast_untrusted << ',' << (c.seed_independent ? 1 : 0) << '\n';
  }
  Write("summary.csv", csv.str());
}

// Rank-sum tests on verified ft within each group, Holm over the group's pairs.
void ReportJob::WriteRankSums() {
  for (const auto& g : groups) {
    std::vector<const Cell*> gc;
    for (const Cell& c : cells)
      if (c.group == g) gc.push_back(&c);
    std::vector<Test> gt;
    for (size_t i = 0; i < gc.size(); ++i)
      for (size_t j = i + 1; j < gc.size(); ++j) {
        std::vector<double> a, b;
        for (const RunRecord* r : gc[i]->runs) a.push_back(r->verified_ft);
        for (const RunRecord* r : gc[j]->runs) b.push_back(r->verified_ft);
        gt.push_back({g, gc[i]->label, gc[j]->label, a.size(), b.size(), MannWhitney(a, b), 1});
      }
    std::vector<double> p;
    for (const Test& t : gt) p.push_back(t.r.p);
    const std::vector<double> adj = HolmAdjust(p);
    for (size_t k = 0; k < gt.size(); ++k) gt[k].p_holm = adj[k];
    tests.insert(tests.end(), gt.begin(), gt.end());
  }
  std::ostringstream s;
  s << "group,label_a,label_b,runs_a,runs_b,u,z,p,p_holm\n";
  for (const Test& t : tests)
    s << CsvField(t.group) << ',' << CsvField(t.a) << ',' << CsvField(t.b) << ',' << t.na << ',' << t.nb << ','
      << CsvNumber(t.r.u) << ',' << CsvNumber(t.r.z) << ',' << CsvNumber(t.r.p) << ',' << CsvNumber(t.p_holm) << '\n';
  Write("ranksum.csv", s.str());
}

// Fixed-target ECDFs and convergence quartiles against cost.
void ReportJob::WriteEcdfAndConvergence() {
  std::ostringstream e, conv;
  e << "group,label,cost,fraction,runs,instances,targets\n";
  conv << "group,label,cost,ft_q1,ft_median,ft_q3,runs\n";
  for (size_t k = 0; k < cells.size(); ++k) {
    const Cell& c = cells[k];
    std::vector<double> hits;
    std::vector<std::vector<double>> at_grid(cost_grid.size());
    for (const RunRecord* r : c.runs) {
      const auto& tr = trace[r->run];
      for (double target : targets) {
        double hit = kInf;
        for (const auto& [cost, ft] : tr)
          if (ft <= target) {
            hit = cost;
            break;
          }
        hits.push_back(hit);
      }
      size_t p = 0;
      double best = kInf;
      for (size_t g = 0; g < cost_grid.size(); ++g) {
        while (p < tr.size() && tr[p].first <= cost_grid[g]) best = std::min(best, tr[p++].second);
        at_grid[g].push_back(best);
      }
    }
    const std::vector<double> y = Ecdf(hits, cost_grid);
    for (size_t g = 0; g < cost_grid.size(); ++g) {
      e << CsvField(c.group) << ',' << CsvField(c.label) << ',' << CsvNumber(cost_grid[g]) << ',' << CsvNumber(y[g])
        << ',' << c.runs.size() << ',' << stats[k].instances << ',' << targets.size() << '\n';
      // Runs with no point yet count as +inf, so the quartiles are of all runs.
      std::vector<double> v = at_grid[g];
      std::sort(v.begin(), v.end());
      auto q = [&](double p) {
        const double pos = p * (v.size() - 1);
        const size_t lo = static_cast<size_t>(std::floor(pos)), hi = std::min(lo + 1, v.size() - 1);
        if (std::isinf(v[lo]) || std::isinf(v[hi])) return v[hi];
        return v[lo] + (pos - lo) * (v[hi] - v[lo]);
      };
      conv << CsvField(c.group) << ',' << CsvField(c.label) << ',' << CsvNumber(cost_grid[g]) << ','
           << CsvNumber(q(0.25)) << ',' << CsvNumber(q(0.5)) << ',' << CsvNumber(q(0.75)) << ',' << v.size() << '\n';
    }
  }
  Write("ecdf.csv", e.str());
  Write("convergence.csv", conv.str());
}

// Performance profiles (ERT per instance) and data profiles (per instance and repetition).
void ReportJob::WriteProfiles() {
  std::ostringstream pp, dp;
  pp << "group,label,tau,rho,problems\n";
  dp << "group,label,alpha,fraction,problems\n";
  std::vector<std::string> profile_groups = groups;
  if (groups.size() > 1) profile_groups.push_back("all");
  for (const std::string& g : profile_groups) {
    std::vector<std::string> problems;
    std::map<std::string, int> dim;
    int reps = 0;
    for (const RunRecord& r : runs)
      if (g == "all" || r.group == g) {
        if (std::find(problems.begin(), problems.end(), r.problem()) == problems.end()) problems.push_back(r.problem());
        dim[r.problem()] = r.dimension;
        reps = std::max(reps, r.repetition + 1);
      }
    std::vector<std::vector<double>> t(problems.size(), std::vector<double>(labels.size(), kInf));
    std::vector<std::vector<double>> d(problems.size() * reps, std::vector<double>(labels.size(), kInf));
    std::vector<int> ddim(problems.size() * reps);
    for (size_t p = 0; p < problems.size(); ++p) {
      for (int q = 0; q < reps; ++q) ddim[p * reps + q] = dim[problems[p]];
      for (size_t l = 0; l < labels.size(); ++l) {
        std::vector<double> cost;
        std::vector<bool> succ;
        for (const RunRecord& r : runs)
          if (r.problem() == problems[p] && r.label == labels[l] && (g == "all" || r.group == g)) {
            cost.push_back(r.cost);
            succ.push_back(r.success);
            if (r.success) d[p * reps + r.repetition][l] = r.cost;
          }
        t[p][l] = Ert(cost, succ);
      }
    }
    const std::vector<Curve> perf = PerformanceProfiles(t), data = DataProfiles(d, ddim);
    for (size_t l = 0; l < labels.size(); ++l) {
      // The curve from tau = 1 on: rho(1) is the share of problems the variant solved best.
      const double rho1 = !perf[l].x.empty() && perf[l].x[0] <= 1 ? perf[l].y[0] : 0.0;
      pp << CsvField(g) << ',' << CsvField(labels[l]) << ",1," << CsvNumber(rho1) << ',' << problems.size() << '\n';
      for (size_t i = 0; i < perf[l].x.size(); ++i)
        if (perf[l].x[i] > 1)
          pp << CsvField(g) << ',' << CsvField(labels[l]) << ',' << CsvNumber(perf[l].x[i]) << ','
             << CsvNumber(perf[l].y[i]) << ',' << problems.size() << '\n';
      for (size_t i = 0; i < data[l].x.size(); ++i)
        dp << CsvField(g) << ',' << CsvField(labels[l]) << ',' << CsvNumber(data[l].x[i]) << ','
           << CsvNumber(data[l].y[i]) << ',' << d.size() << '\n';
    }
  }
  Write("perf_profile.csv", pp.str());
  Write("data_profile.csv", dp.str());
}

// summary.md and summary.tex.
void ReportJob::WriteTables() {
  std::ostringstream md, tex;
  const std::string hash = manifest.value("/suite/sha256"_json_pointer, std::string());
  md << "# Suite " << suite_name << "\n\n";
  md << "Suite file `" << manifest.value("/suite/path"_json_pointer, std::string()) << "` (SHA-256 `" << hash << "`), "
     << runs.size() << " runs; budget ";
  if (const long per = manifest.value("/budget/max_cost_per_parameter"_json_pointer, 0L); per > 0)
    md << per << " rollout cost per free parameter";
  else
    md << manifest.value("/budget/max_cost"_json_pointer, 0L) << " rollout cost";
  const double wall = manifest.value("/budget/max_wall_s"_json_pointer, 0.0);
  if (wall > 0) md << " and " << wall << " s wall";
  md << " per run. "
     << (has_check ? "Success: verified ft <= eps0 by both figures of the verification pair (CVODES Adams-Moulton and "
                     "Runge-Kutta-Fehlberg 7(8)); "
                     "marginal: the two straddle eps0 (neither success nor failure); failure: both above eps0. "
                   : "Success: verified ft <= eps0 (CVODES reference; this runs.csv has one reference figure, so "
                     "no run is marginal). ")
     << "ERT: the cost "
        "(or seconds) of all runs until success or end, over the number of successes (COCO), with a 95% "
        "percentile bootstrap interval ("
     << draws
     << " draws). Success intervals: 95% Wilson. At 100 eps0 and eps0/100 a success is a verified ft "
        "at or below that target, and it costs up to its first trace point there. tf and peak torque: medians "
        "over successes.";
  if (std::any_of(cells.begin(), cells.end(), [](const Cell& c) { return c.seed_independent; }))
    md << " A variant marked \"1 run per instance\" reads no seed (OptimizerInfo::seed_independent): the suite ran "
          "it once per instance, since its repetitions would be copies of one run, so its runs count instances and "
          "its intervals rest on those alone.";
  md << "\n\n";
  tex << "% pendubench report of suite " << LatexEscape(suite_name) << " (SHA-256 " << hash
      << "); needs \\usepackage{booktabs}\n";
  for (const std::string& g : groups) {
    int n = 0;
    std::set<std::string> inst;
    for (const RunRecord& r : runs)
      if (r.group == g) ++n, inst.insert(r.problem());
    md << "## Group " << g << " (" << n << " runs on " << inst.size() << " instances)\n\n";
    md << "| variant | optimizer | runs | instances | success at eps0 [95% CI] | marginal | ERT cost [95% CI] | "
          "ERT s [95% CI] | success (ERT cost) at 100 eps0 | ... at eps0/100 | verified ft median [q1, q3], all runs | "
          "tf s median, successes | peak torque N m median, successes |\n";
    md << "|---|---|---:|---:|---|---:|---|---|---|---|---|---:|---:|\n";
    std::ostringstream anatomy;
    anatomy << "Verified ft among successes, and where the failures ended (error: numerical failure or backend "
               "error; basin: w on its lower bound with small amplitudes; bound: a parameter on a box bound, the "
               "most frequent set named; experiments/record/anatomy.h):\n\n"
               "| variant | successes | verified ft median [q1, q3], successes | in (0.9 eps0, eps0] | failures | "
               "error | basin | bound | elsewhere |\n|---|---:|---|---:|---:|---:|---:|---|---:|\n";
    tex << "\\begin{table}\n\\centering\n\\caption{Suite " << LatexEscape(suite_name) << ", group " << LatexEscape(g)
        << ": " << n << " runs on " << inst.size()
        << " instances; success at eps0, marginal runs apart; verified $f_t$ median over all runs, $t_f$ median "
           "over successes.}\n";
    tex << "\\begin{tabular}{llrrlrllr}\n\\toprule\nVariant & Optimizer & Runs & Inst. & Success [95\\% CI] & "
           "Marg. & ERT cost [95\\% CI] & Verified $f_t$ median & $t_f$ (s) \\\\\n\\midrule\n";
    for (size_t k = 0; k < cells.size(); ++k) {
      if (cells[k].group != g) continue;
      const Stats& s = stats[k];
      const Cell& c = cells[k];
      char succ[96];
      std::snprintf(succ, sizeof succ, "%d/%d = %.2f [%.2f, %.2f]", s.successes, s.n, double(s.successes) / s.n,
                    s.wilson.lo, s.wilson.hi);
      const std::string ert = Shown(s.ert_cost, NumberStyle::kGeneral, 4) + " [" +
                              Shown(s.ert_cost_ci.lo, NumberStyle::kGeneral, 4) + ", " +
                              Shown(s.ert_cost_ci.hi, NumberStyle::kGeneral, 4) + "]";
      const std::string ert_s = Shown(s.ert_s, NumberStyle::kGeneral, 3) + " [" +
                                Shown(s.ert_s_ci.lo, NumberStyle::kGeneral, 3) + ", " +
                                Shown(s.ert_s_ci.hi, NumberStyle::kGeneral, 3) + "]";
      auto other = [&](int k) {
        return std::to_string(s.other_successes[k]) + "/" + std::to_string(s.n) + " (" +
               Shown(s.other_ert_cost[k], NumberStyle::kGeneral, 4) + ")";
      };
      auto ended = [&](const char* e) { return std::to_string(s.endings.count(e) ? s.endings.at(e) : 0); };
      std::string bound = ended("bound");
      if (s.top_bound_n > 0) bound += " (" + s.top_bound.substr(6) + ": " + std::to_string(s.top_bound_n) + ")";
      anatomy << "| " << c.label << " | " << s.successes << " | "
              << Shown(s.success_ft.median, NumberStyle::kGeneral, 3) << " ["
              << Shown(s.success_ft.q1, NumberStyle::kGeneral, 3) << ", "
              << Shown(s.success_ft.q3, NumberStyle::kGeneral, 3) << "] | " << s.near_eps0 << " | " << s.failures
              << " | " << ended("error") << " | " << ended("low_energy_basin") << " | " << bound << " | "
              << ended("elsewhere") << " |\n";
      const std::string shown_label = c.label + (c.seed_independent ? kOneRunMark : "");
      md << "| " << shown_label << " | " << c.optimizer << " | " << s.n << " | " << s.instances << " | " << succ
         << " | " << s.marginal << " | " << ert << " | " << ert_s << " | " << other(0) << " | " << other(1) << " | "
         << Shown(s.ft.median, NumberStyle::kGeneral, 3) << " [" << Shown(s.ft.q1, NumberStyle::kGeneral, 3) << ", "
         << Shown(s.ft.q3, NumberStyle::kGeneral, 3) << "] | " << Shown(s.tf.median, NumberStyle::kFixed, 4) << " | "
         << Shown(s.peak.median, NumberStyle::kFixed, 3) << " |\n";
      tex << LatexEscape(shown_label) << " & " << LatexEscape(c.optimizer) << " & " << s.n << " & " << s.instances
          << " & " << LatexEscape(succ) << " & " << s.marginal << " & " << LatexEscape(ert) << " & "
          << LatexEscape(Shown(s.ft.median, NumberStyle::kGeneral, 3)) << " & "
          << Shown(s.tf.median, NumberStyle::kFixed, 4) << " \\\\\n";
    }
    tex << "\\bottomrule\n\\end{tabular}\n\\end{table}\n\n";
    md << "\n" << anatomy.str() << "\n";
    bool any = false;
    for (const Test& t : tests)
      if (t.group == g) {
        if (!any)
          md << "Rank-sum tests on verified ft (Mann-Whitney U, normal approximation with tie correction; Holm over "
                "this group's pairs):\n\n| a | b | runs a | runs b | U | z | p | p (Holm) |\n|---|---|---:|---:|---:|"
                "---:|---:|---:|\n";
        any = true;
        md << "| " << t.a << " | " << t.b << " | " << t.na << " | " << t.nb << " | "
           << Shown(t.r.u, NumberStyle::kFixed, 1) << " | " << Shown(t.r.z, NumberStyle::kFixed, 3) << " | "
           << Shown(t.r.p, NumberStyle::kGeneral, 3) << " | " << Shown(t.p_holm, NumberStyle::kGeneral, 3) << " |\n";
      }
    if (any) md << "\n";
  }
  Write("summary.md", md.str());
  Write("summary.tex", tex.str());
}

void ReportJob::MakeFigures() {
  if (!options.figures) return;
  const std::string script = FindScript(options);
  if (script.empty()) {
    outcome.figures_note =
        "figures skipped: experiments/plots/suite_figures.py not found (set PENDUBENCH_FIGURE_SCRIPT)";
    return;
  }
  if (::access(options.python.c_str(), X_OK) != 0) {
    outcome.figures_note = "figures skipped: " + options.python + " not found";
    return;
  }
  const std::string check = "'" + options.python + "' -c 'import matplotlib' >/dev/null 2>&1";
  if (std::system(check.c_str()) != 0) {
    outcome.figures_note = "figures skipped: matplotlib is not installed for " + options.python;
    return;
  }
  const std::string cmd = "MPLBACKEND=Agg '" + options.python + "' '" + script + "' '" + dir.string() + "'";
  if (std::system(cmd.c_str()) != 0) {
    outcome.figures_note = "figures failed: " + cmd;
    return;
  }
  outcome.files.push_back((dir / "figures").string());
}

}  // namespace

ReportOutcome WriteReport(const std::string& dir_text, const ReportOptions& options) {
  ReportJob job;
  job.dir = fs::path(dir_text);
  job.dir_text = dir_text;
  job.options = options;
  job.ReadRunFiles();
  job.ArrangeCells();
  job.WriteSummaryCsv();
  job.WriteRankSums();
  job.WriteEcdfAndConvergence();
  job.WriteProfiles();
  job.WriteTables();
  job.MakeFigures();
  return job.outcome;
}

}  // namespace pendubench
