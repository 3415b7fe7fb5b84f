#include "experiments/record/run_record.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <stdexcept>

#include "core/format.h"
#include "experiments/record/anatomy.h"
#include "experiments/record/csv.h"

namespace pendubench {

const char* const kTraceCsvHeader = "run,rollouts,derivative_rollouts,cost,ft,wall_s";

const char* ToString(ColumnType t) {
  switch (t) {
    case ColumnType::kInteger: return "integer";
    case ColumnType::kSeed: return "seed";
    case ColumnType::kCount: return "count";
    case ColumnType::kReal: return "real";
    case ColumnType::kFlag: return "flag";
    case ColumnType::kText: return "text";
  }
  return "?";
}

const char* ToString(ColumnRole r) {
  switch (r) {
    case ColumnRole::kIdentity: return "identity";
    case ColumnRole::kOutcome: return "outcome";
    case ColumnRole::kParameter: return "parameter";
    case ColumnRole::kTiming: return "timing";
  }
  return "?";
}

namespace {

using Get = std::function<std::string(const RunFacts&)>;

std::string OneLine(std::string s) {
  for (char& c : s)
    if (c == '\n' || c == '\r') c = ' ';
  return s;
}

// The run ended normally with a best point: the cells of the point and its verification exist.
bool HasPoint(const RunFacts& f) { return f.result && !f.result->theta.empty(); }

std::string StatusOf(const RunFacts& f) { return f.result ? ToString(f.result->status) : "backend_error"; }

bool IsError(const std::string& status) { return status == "backend_error" || status == "numerical_failure"; }

// A figure of the best point's verified report.
Get Verified(double TerminalReport::*field) {
  return [field](const RunFacts& f) { return HasPoint(f) ? FormatNumber(f.result->verified.*field) : std::string(); };
}

// Joint j (0-based) of a per-joint vector of the verified report.
Get Joint(std::vector<double> TerminalReport::*field, size_t j) {
  return [field, j](const RunFacts& f) {
    if (!HasPoint(f)) return std::string();
    const std::vector<double>& v = f.result->verified.*field;
    return j < v.size() ? FormatNumber(v[j]) : std::string();
  };
}

// A count of the Objective, present whenever the run finished.
Get Count(long Result::*field) {
  return [field](const RunFacts& f) { return f.result ? std::to_string(f.result->*field) : std::string(); };
}

// Entry k of the best point's full harmonic set (fixed parameters too), when `applies` to its case.
Get FullValue(std::function<int(const ControllerLayout&)> position) {
  return [position](const RunFacts& f) {
    if (!HasPoint(f)) return std::string();
    const ControllerLayout& layout = f.problem_case->layout;
    const int k = position(layout);
    return k < 0 ? std::string() : FormatNumber(layout.FullValues(f.result->theta)[static_cast<size_t>(k)]);
  };
}

}  // namespace

RunRecordColumns::RunRecordColumns(const std::vector<const Case*>& cases) {
  int harmonics = 1, links = 2;
  std::vector<std::string> named;  // parameters of the cases with a series per active joint
  for (const Case* c : cases) {
    harmonics = std::max(harmonics, c->layout.harmonics());
    links = std::max(links, c->links());
    if (c->layout.num_series() > 1)
      for (const ParameterSpec& p : c->layout.parameters())
        if (p.name != "w" && std::find(named.begin(), named.end(), p.name) == named.end()) named.push_back(p.name);
  }
  using T = ColumnType;
  using R = ColumnRole;
  auto add = [&](std::string name, T type, std::string unit, std::string meaning, R role, Get get) {
    columns_.push_back({std::move(name), type, std::move(unit), std::move(meaning), role, std::move(get)});
  };
  add("run", T::kInteger, "", "index in the suite's run list (0-based)", R::kIdentity,
      [](const RunFacts& f) { return std::to_string(f.id.index); });
  add("suite", T::kText, "", "the suite's name", R::kIdentity, [](const RunFacts& f) { return f.id.suite; });
  add("group", T::kText, "", "the statistics group of the instance", R::kIdentity,
      [](const RunFacts& f) { return f.id.group; });
  add("case", T::kText, "", "the listed case's or the generator's name", R::kIdentity,
      [](const RunFacts& f) { return f.id.family; });
  add("instance", T::kInteger, "", "0 for a listed case, k for the generator's instance NAME#k", R::kIdentity,
      [](const RunFacts& f) { return std::to_string(f.id.instance); });
  add("label", T::kText, "", "the optimizer variant's label", R::kIdentity,
      [](const RunFacts& f) { return f.id.label; });
  add("optimizer", T::kText, "", "the registered optimizer", R::kIdentity,
      [](const RunFacts& f) { return f.id.optimizer; });
  add("repetition", T::kInteger, "", "0-based repetition", R::kIdentity,
      [](const RunFacts& f) { return std::to_string(f.id.repetition); });
  add("seed", T::kSeed, "", "the run's seed: a hash of suite, case, instance, label and repetition", R::kIdentity,
      [](const RunFacts& f) { return std::to_string(f.id.seed); });
  add("dimension", T::kInteger, "", "free parameters n", R::kIdentity,
      [](const RunFacts& f) { return std::to_string(f.problem_case->layout.num_free()); });
  add("eps0", T::kReal, "", "the success threshold on the verified ft", R::kIdentity,
      [](const RunFacts& f) { return FormatNumber(f.problem_case->eps0); });
  add("status", T::kText, "", "the run's Status name (backend_error for an exception)", R::kOutcome, StatusOf);
  add("success", T::kFlag, "", "1 if both verified figures are at or below eps0", R::kOutcome,
      [](const RunFacts& f) { return f.result && f.result->success ? "1" : "0"; });
  add("ft", T::kReal, "", "best ft (eq. 19) by the fast integrator", R::kOutcome,
      [](const RunFacts& f) { return HasPoint(f) ? FormatNumber(f.result->ft) : std::string(); });
  add("verified_ft", T::kReal, "", "ft of the best point by the reference (CVODES Adams-Moulton)", R::kOutcome,
      Verified(&TerminalReport::ft));
  add("err_q1", T::kReal, "rad", "q1(tf) - qd1 by the reference", R::kOutcome, Joint(&TerminalReport::err_q, 0));
  add("err_q2", T::kReal, "rad", "q2(tf) - qd2 by the reference", R::kOutcome, Joint(&TerminalReport::err_q, 1));
  add("dq1", T::kReal, "rad/s", "q1'(tf) by the reference", R::kOutcome, Joint(&TerminalReport::dq, 0));
  add("dq2", T::kReal, "rad/s", "q2'(tf) by the reference", R::kOutcome, Joint(&TerminalReport::dq, 1));
  add("tf_s", T::kReal, "s", "the control's duration 2 pi / w", R::kOutcome, Verified(&TerminalReport::tf_s));
  auto one_series = [](const ControllerLayout& l) { return l.num_series() == 1; };
  add("w", T::kReal, "rad/s", "the best point's frequency", R::kParameter,
      FullValue([](const ControllerLayout&) { return 0; }));
  for (int i = 0; i < harmonics; ++i)
    add("A" + std::to_string(i + 1), T::kReal, "N m",
        "amplitude of harmonic " + std::to_string(i + 1) + " (one series; empty where the case has fewer)",
        R::kParameter,
        FullValue([=](const ControllerLayout& l) { return one_series(l) && i < l.harmonics() ? 1 + i : -1; }));
  for (int i = 0; i < harmonics; ++i)
    add("phi" + std::to_string(i + 1), T::kReal, "rad", "phase of harmonic " + std::to_string(i + 1) + " (one series)",
        R::kParameter, FullValue([=](const ControllerLayout& l) {
          return one_series(l) && i < l.harmonics() ? 1 + l.harmonics() + i : -1;
        }));
  for (int j = 3; j <= links; ++j)
    add("err_q" + std::to_string(j), T::kReal, "rad", "joint " + std::to_string(j) + "'s q(tf) - qd (chains)",
        R::kOutcome, Joint(&TerminalReport::err_q, static_cast<size_t>(j - 1)));
  for (int j = 3; j <= links; ++j)
    add("dq" + std::to_string(j), T::kReal, "rad/s", "joint " + std::to_string(j) + "'s q'(tf) (chains)", R::kOutcome,
        Joint(&TerminalReport::dq, static_cast<size_t>(j - 1)));
  for (const std::string& name : named)
    add(name, T::kReal, name[0] == 'A' ? "N m" : "rad",
        "a parameter of a series per active joint (Aj_i, phij_i: joint j, harmonic i)", R::kParameter,
        FullValue([name, one_series](const ControllerLayout& l) {
          if (one_series(l)) return -1;
          const auto& ps = l.parameters();
          for (size_t k = 0; k < ps.size(); ++k)
            if (ps[k].name == name) return static_cast<int>(k);
          return -1;
        }));
  add("rollouts", T::kCount, "", "the Objective's fitness rollouts", R::kOutcome, Count(&Result::rollouts));
  add("derivative_rollouts", T::kCount, "", "its derivative rollouts (a Jacobian: one)", R::kOutcome,
      Count(&Result::derivative_rollouts));
  add("cost", T::kCount, "",
      "in base rollouts (80 steps): each rollout, and n + 1 per derivative rollout, times ceil(steps / 80) of the "
      "fidelity it ran at, plus 50 per reference solve of the polish and the fidelity checks",
      R::kOutcome, Count(&Result::cost));
  add("peak_torque_nm", T::kReal, "N m", "max |u| over [0, tf] (the largest over the active joints)", R::kOutcome,
      Verified(&TerminalReport::peak_torque_nm));
  add("effort", T::kReal, "N^2 m^2 s", "the integral of u^2 over [0, tf] (summed over the active joints)", R::kOutcome,
      Verified(&TerminalReport::effort));
  add("backend_code", T::kCount, "", "the library's own return code", R::kOutcome,
      [](const RunFacts& f) { return f.result ? std::to_string(f.result->backend_code) : std::string(); });
  add("verified_ft_check", T::kReal, "", "ft by the reference's check figure (Runge-Kutta-Fehlberg 7(8))", R::kOutcome,
      [](const RunFacts& f) {
        return HasPoint(f) && !std::isnan(f.result->verified.ft_check) ? FormatNumber(f.result->verified.ft_check)
                                                                       : std::string();
      });
  add("marginal", T::kFlag, "", "1 if verified_ft and verified_ft_check straddle eps0 (then success is 0)", R::kOutcome,
      [](const RunFacts& f) { return f.result && f.result->marginal ? "1" : "0"; });
  add("ended_at", T::kText, "",
      "where an unsuccessful run ended (experiments/record/anatomy.h): error, low_energy_basin, bound:NAMES or "
      "elsewhere; empty for a success or a marginal run",
      R::kOutcome, [](const RunFacts& f) {
        if (!f.result) return std::string("error");
        const Result& r = *f.result;
        return EndedAt(f.problem_case->layout, r.theta, r.success || r.marginal, IsError(StatusOf(f)));
      });
  add("message", T::kText, "", "the stop reason", R::kOutcome,
      [](const RunFacts& f) { return OneLine(f.result ? f.result->message : "exception: " + f.error); });
  add("fast_error", T::kReal, "",
      "SteeringProblem::FastError at the best point: above 1e-6 the fast figure the optimizer saw is not trusted "
      "there (the verified one decides)",
      R::kOutcome, [](const RunFacts& f) { return HasPoint(f) ? FormatNumber(f.fast_error) : std::string(); });
  add("steps", T::kCount, "",
      "the fast integrator's steps over [0, tf] the run ended at (core/fidelity.h: the case file's, or the automatic "
      "choice and its refinements); a rollout counts ceil(steps / 80) in cost",
      R::kOutcome, [](const RunFacts& f) { return f.steps > 0 ? std::to_string(f.steps) : std::string(); });
  add("refinements", T::kCount, "", "the doublings of the steps at false targets during the run", R::kOutcome,
      [](const RunFacts& f) { return f.steps > 0 ? std::to_string(f.refinements) : std::string(); });
  add("polish", T::kFlag, "", "1 if the reference polish was on (core/polish.h)", R::kOutcome,
      [](const RunFacts& f) { return f.result && f.result->polish ? "1" : "0"; });
  add("polish_steps", T::kCount, "", "the polish's accepted Gauss-Newton steps", R::kOutcome,
      [](const RunFacts& f) { return f.result ? std::to_string(f.result->polish_steps) : std::string(); });
  add("polish_cost", T::kCount, "",
      "the polish's cost in base rollouts, part of cost: its Jacobians (n + 1 rollouts each at the run's fidelity) "
      "and reference solves (50 each)",
      R::kOutcome, [](const RunFacts& f) { return f.result ? std::to_string(f.result->polish_cost) : std::string(); });
  add("wall_s", T::kReal, "s", "the run's wall time", R::kTiming,
      [](const RunFacts& f) { return FormatNumber(f.result ? f.result->wall_s : 0.0); });
  add("cpu_s", T::kReal, "s", "the worker thread's CPU time for the run, verification included", R::kTiming,
      [](const RunFacts& f) { return FormatNumber(f.result ? f.cpu_s : 0.0); });
}

std::vector<std::string> RunRecordColumns::Names() const {
  std::vector<std::string> names;
  for (const RunColumn& c : columns_) names.push_back(c.name);
  return names;
}

std::string RunRecordColumns::HeaderLine() const { return Join(Names(), ","); }

std::string RunRecordColumns::Row(const RunFacts& run) const {
  std::string line;
  for (size_t k = 0; k < columns_.size(); ++k) {
    if (k) line += ',';
    const std::string cell = columns_[k].get(run);
    // Text is quoted where it must be (RFC 4180); an empty cell is no value.
    line += columns_[k].type == ColumnType::kText && !cell.empty() ? CsvField(cell) : cell;
  }
  return line + "\n";
}

int RunRecordColumns::Index(std::string_view name) const {
  for (size_t k = 0; k < columns_.size(); ++k)
    if (columns_[k].name == name) return static_cast<int>(k);
  return -1;
}

bool RunRecordColumns::Identifies(const std::vector<std::string>& row, const RunIdentity& id) const {
  if (row.size() != columns_.size()) return false;
  RunFacts facts;
  facts.id = id;
  for (size_t k = 0; k < columns_.size(); ++k) {
    const RunColumn& c = columns_[k];
    // dimension and eps0 are the instance's, which the identity alone does not give.
    if (c.role != ColumnRole::kIdentity || c.name == "dimension" || c.name == "eps0") continue;
    if (row[k] != c.get(facts)) return false;
  }
  return true;
}

nlohmann::json RunRecordColumns::Schema() const {
  nlohmann::json out = nlohmann::json::array();
  for (const RunColumn& c : columns_)
    out.push_back({{"name", c.name},
                   {"type", ToString(c.type)},
                   {"unit", c.unit},
                   {"meaning", c.meaning},
                   {"role", ToString(c.role)}});
  return out;
}

std::string TraceRows(int run, const std::vector<TracePoint>& trace) {
  std::string out;
  for (const TracePoint& p : trace)
    out += std::to_string(run) + "," + std::to_string(p.rollouts) + "," + std::to_string(p.derivative_rollouts) + "," +
           std::to_string(p.cost) + "," + FormatNumber(p.ft) + "," + FormatNumber(p.wall_s) + "\n";
  return out;
}

std::vector<RecordedRun> ReadRunRecords(const std::string& path) {
  const CsvTable t = ReadCsv(path);
  auto col = [&](const std::string& name) {
    const int c = t.Column(name);
    if (c < 0) throw std::invalid_argument("report: " + path + " has no column '" + name + "'");
    return c;
  };
  const int c_run = col("run"), c_group = col("group"), c_case = col("case"), c_inst = col("instance"),
            c_label = col("label"), c_opt = col("optimizer"), c_rep = col("repetition"), c_dim = col("dimension"),
            c_status = col("status"), c_succ = col("success"), c_vft = col("verified_ft"), c_tf = col("tf_s"),
            c_peak = col("peak_torque_nm"), c_cost = col("cost"), c_wall = col("wall_s"), c_eps0 = col("eps0");
  // Columns that older runs.csv files lack.
  const int c_check = t.Column("verified_ft_check"), c_marginal = t.Column("marginal"), c_ended = t.Column("ended_at"),
            c_fast = t.Column("fast_error");
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<RecordedRun> runs;
  for (const auto& r : t.rows) {
    RecordedRun x;
    x.run = std::stoi(r[c_run]);
    x.group = r[c_group];
    x.case_name = r[c_case];
    x.instance = std::stoi(r[c_inst]);
    x.label = r[c_label];
    x.optimizer = r[c_opt];
    x.repetition = std::stoi(r[c_rep]);
    x.dimension = std::stoi(r[c_dim]);
    x.status = r[c_status];
    x.success = r[c_succ] == "1";
    x.verified_ft = ParseCsvNumber(r[c_vft], std::numeric_limits<double>::infinity());
    x.tf_s = ParseCsvNumber(r[c_tf], nan);
    x.peak_nm = ParseCsvNumber(r[c_peak], nan);
    x.cost = ParseCsvNumber(r[c_cost], 0);
    x.wall_s = ParseCsvNumber(r[c_wall], 0);
    x.eps0 = ParseCsvNumber(r[c_eps0], 0);
    if (c_check >= 0) x.verified_ft_check = ParseCsvNumber(r[c_check], nan);
    if (c_marginal >= 0) x.marginal = r[c_marginal] == "1";
    if (c_ended >= 0) x.ended_at = r[c_ended];
    if (c_fast >= 0) x.fast_error = ParseCsvNumber(r[c_fast], nan);
    runs.push_back(std::move(x));
  }
  return runs;
}

bool HasCheckFigure(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string header;
  std::getline(in, header);
  const std::vector<std::string> names = SplitCsvLine(header);
  return std::find(names.begin(), names.end(), "verified_ft_check") != names.end();
}

}  // namespace pendubench
