// The robustness study: spec validation, the expansion into closed loops, one closed loop's row,
// and the folder (samples.csv, summary.csv/.md/.tex, manifest.json) with its resume.
#include "experiments/robustness/robustness.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "core/format.h"
#include "core/parallel.h"
#include "core/problem.h"
#include "core/random.h"
#include "core/reference.h"
#include "core/toml_view.h"
#include "experiments/io/files.h"
#include "experiments/io/theta_input.h"
#include "experiments/record/csv.h"
#include "experiments/suite/folder.h"
#include "experiments/suite/instances.h"
#include "experiments/suite/manifest.h"
#include "experiments/suite/suite.h"

namespace pendubench {
namespace robustness_impl {
namespace fs = std::filesystem;

constexpr int kMaxSamples = 100000;
constexpr long kMaxLoops = 10000000;
constexpr double kMaxHorizonS = 1000;
const std::vector<std::string> kFamilies{"none", "constant", "sinusoid", "noise", "impulse"};
// The figures of a closed loop, in samples.csv's order; summary.csv gives median, p90 and worst of each.
const std::vector<std::string> kFigures{
    "angle_error_tf", "speed_tf", "ft_tf", "angle_error_h", "speed_h", "ft_h", "max_angle_error_after_tf"};

NumberRule Range(double lo, double hi) {
  return {"a number in [" + FormatNumber(lo) + ", " + FormatNumber(hi) + "]",
          [lo, hi](double v) { return std::isfinite(v) && v >= lo && v <= hi; }};
}

std::string Resolve(const std::string& spec_path, const std::string& p) {
  const fs::path path(p);
  if (path.is_absolute()) return path.string();
  return (fs::path(spec_path).parent_path() / path).lexically_normal().string();
}

// The runs folder's suite file: as recorded (relative to where the runs were started), tried from the
// working directory and then from each folder above the runs folder.
std::string FindSuiteFile(const std::string& recorded, const fs::path& runs_dir) {
  if (fs::path(recorded).is_absolute() || fs::exists(recorded)) return recorded;
  for (fs::path dir = fs::absolute(runs_dir); !dir.empty(); dir = dir.parent_path()) {
    if (fs::exists(dir / recorded)) return (dir / recorded).string();
    if (dir == dir.parent_path()) break;
  }
  return "";
}

std::vector<RobustSolution> SolutionsFromRuns(const TomlView& v, const std::string& dir) {
  const fs::path runs_dir(dir);
  const std::string runs_csv = (runs_dir / "runs.csv").string(), manifest_path = (runs_dir / "manifest.json").string();
  if (!fs::exists(runs_csv) || !fs::exists(manifest_path))
    v.Fail("runs",
           "must be a runs folder with runs.csv and manifest.json (as `pendubench run` writes), got \"" + dir + "\"");
  nlohmann::json manifest;
  try {
    manifest = nlohmann::json::parse(ReadFile(manifest_path));
  } catch (const std::exception& e) {
    v.Fail("runs", manifest_path + " is not readable JSON: " + e.what());
  }
  if (!manifest.contains("suite") || !manifest["suite"].contains("path") || !manifest.contains("resolved_instances"))
    v.Fail("runs", manifest_path + " has no suite.path or resolved_instances (a manifest of an older build)");
  const std::string recorded = manifest["suite"]["path"].get<std::string>();
  const std::string suite_file = FindSuiteFile(recorded, runs_dir);
  if (suite_file.empty())
    v.Fail("runs",
           "the runs' suite file " + recorded + " is found neither from the working directory nor above " + dir);
  const Suite suite = LoadSuite(suite_file);
  std::map<std::pair<std::string, int>, std::pair<std::string, std::string>> names;  // (group, k) -> name, sha
  for (const auto& inst : manifest["resolved_instances"])
    names[{inst["group"].get<std::string>(), inst["instance"].get<int>()}] = {inst["name"].get<std::string>(),
                                                                              inst["sha256"].get<std::string>()};
  const CsvTable table = ReadCsv(runs_csv);
  auto column = [&](const std::string& name) {
    const int c = table.Column(name);
    if (c < 0) v.Fail("runs", runs_csv + " has no column " + name);
    return c;
  };
  const int c_success = column("success"), c_group = column("group"), c_instance = column("instance"),
            c_label = column("label"), c_optimizer = column("optimizer"), c_rep = column("repetition"),
            c_run = column("run");
  std::vector<RobustSolution> out;
  for (const auto& row : table.rows) {
    if (row[c_success] != "1") continue;
    const auto it = names.find({row[c_group], std::stoi(row[c_instance])});
    if (it == names.end())
      v.Fail("runs", runs_csv + " run " + row[c_run] + ": its instance is not in manifest.json's resolved_instances");
    const Case& c = FindInstance(suite, it->second.first).problem_case;
    if (ResolvedSha256(c) != it->second.second)
      v.Fail("runs", "instance " + it->second.first + " of " + suite_file +
                         " no longer resolves to the numbers the runs were made on (sha256 differs)");
    RobustSolution s;
    s.id = it->second.first + "/" + row[c_label] + "/" + row[c_rep];
    s.optimizer = row[c_optimizer];
    s.source = runs_csv + " run " + row[c_run];
    s.problem_case = c;
    for (int p : c.layout.free_positions()) {
      const std::string& name = c.layout.parameters()[p].name;
      const int col = column(name);
      const double value = ParseCsvNumber(row[col], std::numeric_limits<double>::quiet_NaN());
      if (!std::isfinite(value)) v.Fail("runs", runs_csv + " run " + row[c_run] + ": " + name + " is not a number");
      s.theta.push_back(value);
    }
    out.push_back(std::move(s));
  }
  if (out.empty()) v.Fail("runs", runs_csv + " has no verified success (success = 1)");
  return out;
}

RobustSolution SolutionFromFile(const TomlView& s, const std::string& spec_path) {
  s.AllowOnly({"case", "instance", "theta_file", "id"});
  const auto case_file = s.OptString("case");
  if (!case_file) s.Fail("case", "missing; required: a case file (or a suite file with instance)");
  const auto theta_file = s.OptString("theta_file");
  if (!theta_file) s.Fail("theta_file", "missing; required: a solution file as `solve --out` writes");
  RobustSolution out;
  out.problem_case = LoadCaseOrInstance(Resolve(spec_path, *case_file), s.OptString("instance").value_or(""));
  const std::string theta_path = Resolve(spec_path, *theta_file);
  const toml::table table = ParseTomlFile(theta_path, "solution");
  if (const auto name = table["case"].value<std::string>(); name && *name != out.problem_case.name)
    s.Fail("theta_file", theta_path + " is a solution of case " + *name + ", not of " + out.problem_case.name);
  out.theta = ParseSolutionTheta(table, theta_path, out.problem_case.layout);
  out.optimizer = table["optimizer"].value<std::string>().value_or("");
  out.id = s.OptString("id").value_or(fs::path(theta_path).stem().string());
  out.source = theta_path;
  return out;
}

DisturbanceFamily ParseFamily(const TomlView& d, int links_lo, bool all_paper) {
  DisturbanceFamily f;
  const auto family = d.OptChoice("family", kFamilies);
  if (!family) d.Fail("family", "missing; required: one of " + Join(kFamilies));
  f.family = *family;
  std::vector<std::string> allowed{"family", "joint"};
  if (f.family != "none") allowed.push_back("magnitudes");
  if (f.family == "sinusoid") allowed.insert(allowed.end(), {"frequency_rad_s", "phase_rad"});
  if (f.family == "noise") allowed.insert(allowed.end(), {"cutoff_rad_s", "components"});
  if (f.family == "impulse") allowed.insert(allowed.end(), {"time_s", "width_s"});
  d.AllowOnly(allowed);
  if (f.family == "none") {
    f.magnitudes = {0};
  } else {
    f.magnitudes = d.Numbers("magnitudes", 0, "[m1, m2, ...] in N m",
                             f.family == "noise" ? NumberRule::NonNegative() : NumberRule::Finite());
    if (f.magnitudes.empty()) d.Fail("magnitudes", "must list at least one magnitude");
  }
  f.joint = static_cast<int>(d.OptInteger("joint", 1, kMaxLinks).value_or(1));
  if (all_paper && f.joint != 1)
    d.Fail("joint", "the paper's arm takes the disturbance at joint 1 only (d1 of eqs. 20-22); allowed: 1");
  if (f.joint > links_lo)
    d.Fail("joint", "must be a joint of every solution's arm (the narrowest has " + std::to_string(links_lo) +
                        " links), got " + std::to_string(f.joint));
  if (f.family == "sinusoid") {
    f.frequency_rad_s = d.Number("frequency_rad_s", NumberRule::Positive());
    f.phase_rad = d.Number("phase_rad", NumberRule::Finite(), 0.0);
  }
  if (f.family == "noise") {
    f.cutoff_rad_s = d.Number("cutoff_rad_s", NumberRule::Positive());
    f.components = static_cast<int>(d.OptInteger("components", 1, 1000).value_or(32));
  }
  if (f.family == "impulse") {
    f.time_s = d.Number("time_s", NumberRule::NonNegative());
    f.width_s = d.Number("width_s", NumberRule::Positive());
  }
  return f;
}

std::string SettingLabel(const DisturbanceFamily& f, double m, bool observer, double gain) {
  std::string s = f.family;
  if (f.family != "none") s += " " + FormatNumber(m);
  if (f.family == "sinusoid") s += " w=" + FormatNumber(f.frequency_rad_s);
  if (f.family == "noise") s += " cutoff=" + FormatNumber(f.cutoff_rad_s);
  if (f.family == "impulse") s += " t=" + FormatNumber(f.time_s) + " width=" + FormatNumber(f.width_s);
  if (f.joint != 1) s += " joint=" + std::to_string(f.joint);
  s += observer ? " observer on c=" + (gain > 0 ? FormatNumber(gain) : std::string("rule")) : " observer off";
  return s;
}

// The links of a chain case as its file gives them, I about the centre of mass, checked to rebuild
// the case's model. A generated instance's source is "FILE (kind NAME#K)": its file is read.
std::vector<LinkParams> RecoverLinks(const TomlView& v, const std::string& key, const Case& c) {
  std::string file = c.source;
  if (const size_t cut = file.find(" ("); cut != std::string::npos && !fs::exists(file)) file = file.substr(0, cut);
  auto refuse = [&](const std::string& why) {
    v.FailAt(key, "[mismatch] on the chain of case " + c.name + " draws each link's m, L, Lc and I, but " + why +
                      "; give relative = 0 or a case file with [[model.links]]");
  };
  if (!fs::exists(file)) refuse("its case file " + file + " is not readable");
  const toml::table t = ParseTomlFile(file, "case");
  const toml::array* arr = t.at_path("model.links").as_array();
  if (arr == nullptr || static_cast<int>(arr->size()) != c.links()) refuse(file + " has no [[model.links]] for it");
  std::vector<LinkParams> links;
  for (const toml::node& n : *arr) {
    const toml::table* lt = n.as_table();
    if (lt == nullptr) refuse(file + ": model.links holds a non-table");
    LinkParams l;
    l.m = (*lt)["m"].value<double>().value_or(NAN);
    l.l = (*lt)["L"].value<double>().value_or(NAN);
    l.lc = (*lt)["Lc"].value<double>().value_or(NAN);
    l.i = (*lt)["I"].value<double>().value_or(NAN);
    if ((*lt)["inertia_about"].value<std::string>().value_or("") == "joint")
      l.i = std::max(0.0, l.i - l.m * l.lc * l.lc);
    l.about = InertiaAbout::kCentreOfMass;
    links.push_back(l);
  }
  ChainParams rebuilt;
  try {
    rebuilt = ChainFromLinks(links, c.model.passive);
  } catch (const std::exception& e) {
    refuse(file + "'s links are not valid: " + e.what());
  }
  for (int i = 0; i < c.links(); ++i) {
    bool same = std::abs(rebuilt.length_m[i] - c.model.length_m[i]) <= 1e-12 * c.model.length_m[i];
    for (int k = 0; k < c.links(); ++k)
      same = same && std::abs(rebuilt.mu[i][k] - c.model.mu[i][k]) <= 1e-12 * std::max(1.0, std::abs(c.model.mu[i][k]));
    if (!same) refuse(file + "'s [[model.links]] do not give the model of the instance (a generated one?)");
  }
  return links;
}

}  // namespace robustness_impl

std::vector<std::string> MismatchNames(const RobustSolution& s) {
  if (s.problem_case.model.IsPaperArm()) return {"a1", "a2", "a3"};
  std::vector<std::string> names;
  for (int k = 1; k <= s.problem_case.links(); ++k)
    for (const char* p : {"m", "L", "Lc", "I"}) names.push_back(p + std::to_string(k));
  return names;
}

std::vector<std::string> MismatchColumns(const RobustnessSpec& spec) {
  std::vector<std::string> names;
  if (spec.any_paper_arm) names = {"a1", "a2", "a3"};
  for (int k = 1; k <= spec.widest_chain; ++k)
    for (const char* p : {"m", "L", "Lc", "I"}) names.push_back(p + std::to_string(k));
  return names;
}

ChainParams TrueArm(const RobustSolution& s, const std::vector<double>& r) {
  const Case& c = s.problem_case;
  if (c.model.IsPaperArm()) {
    ModelParams p = LumpedFromChain(c.model);
    p.a1 *= 1 + r[0];
    p.a2 *= 1 + r[1];
    p.a3 *= 1 + r[2];
    return ChainFromLumped(p);
  }
  if (s.links.size() != static_cast<size_t>(c.links()))
    throw std::invalid_argument("the links of case " + c.name + " were not recovered");
  std::vector<LinkParams> links = s.links;
  for (size_t k = 0; k < links.size(); ++k) {
    links[k].m *= 1 + r[4 * k];
    links[k].l *= 1 + r[4 * k + 1];
    links[k].lc *= 1 + r[4 * k + 2];
    links[k].i *= 1 + r[4 * k + 3];
  }
  return ChainFromLinks(links, c.model.passive);
}

RobustnessSpec LoadRobustnessSpec(const std::string& path) {
  using namespace robustness_impl;
  RobustnessSpec spec;
  spec.path = path;
  std::string bytes;
  const toml::table table = ParseTomlFile(path, "robustness spec", &bytes);
  spec.sha256 = Sha256Hex(bytes);
  const TomlView v(table, "", path);
  v.AllowOnly({"runs", "solutions", "samples", "seed", "horizon_s", "sample_dt_s", "mismatch", "disturbances",
               "observer", "gains"});
  if (const auto runs = v.OptString("runs")) spec.solutions = SolutionsFromRuns(v, Resolve(path, *runs));
  for (const TomlView& s : v.Tables("solutions")) spec.solutions.push_back(SolutionFromFile(s, path));
  if (spec.solutions.empty()) v.Fail("solutions", "missing; required: runs = \"FOLDER\" or at least one [[solutions]]");
  {
    std::map<std::string, int> seen;
    for (const RobustSolution& s : spec.solutions)
      if (++seen[s.id] > 1) v.Fail("solutions", "solution id \"" + s.id + "\" appears twice; give each an id");
  }
  spec.samples = static_cast<int>(v.OptInteger("samples", 1, kMaxSamples).value_or(200));
  spec.seed = static_cast<uint64_t>(v.OptInteger("seed", 0, std::numeric_limits<int64_t>::max()).value_or(1));
  spec.horizon_s = v.Number("horizon_s", Range(0, kMaxHorizonS), 10.0);
  spec.sample_dt_s = v.Number("sample_dt_s", Range(1e-4, 1), 0.01);
  if (const auto m = v.OptTable("mismatch")) {
    m->AllowOnly({"relative"});
    spec.relative = m->Number("relative", Range(0, 0.5));
  }
  int links_lo = kMaxLinks;
  bool all_paper = true;
  for (size_t i = 0; i < spec.solutions.size(); ++i) {
    RobustSolution& s = spec.solutions[i];
    links_lo = std::min(links_lo, s.problem_case.links());
    const bool paper = s.problem_case.model.IsPaperArm();
    all_paper = all_paper && paper;
    spec.any_paper_arm = spec.any_paper_arm || paper;
    if (!paper) {
      spec.widest_chain = std::max(spec.widest_chain, s.problem_case.links());
      if (spec.relative > 0) s.links = RecoverLinks(v, "mismatch.relative", s.problem_case);
    }
  }
  for (const TomlView& d : v.Tables("disturbances")) spec.disturbances.push_back(ParseFamily(d, links_lo, all_paper));
  if (spec.disturbances.empty()) spec.disturbances.push_back(DisturbanceFamily{"none", {0}});
  // A paper's arm among chains still takes d1 only.
  for (size_t i = 0; i < spec.disturbances.size(); ++i)
    if (spec.disturbances[i].joint != 1)
      for (const RobustSolution& s : spec.solutions)
        if (s.problem_case.model.IsPaperArm())
          v.FailAt("disturbances[" + std::to_string(i) + "].joint",
                   "solution " + s.id + " is on the paper's arm, whose closed loop takes d1 only; allowed: 1");
  if (const toml::node* o = v.Get("observer")) {
    const toml::array* arr = o->as_array();
    if (arr == nullptr || arr->empty())
      v.Fail("observer", "must be a list of \"off\" and \"on\", got " + TomlView::Describe(*o));
    for (const toml::node& e : *arr) {
      const auto s = e.value<std::string>();
      if (!s || (*s != "off" && *s != "on"))
        v.Fail("observer", "must be a list of \"off\" and \"on\", got an element " + TomlView::Describe(e));
      spec.observers.push_back(*s == "on");
    }
  } else {
    spec.observers = {false};
  }
  spec.gains = v.OptNumbers("gains", 0, "[c, ...] (0: the rule's gain)", NumberRule::NonNegative())
                   .value_or(std::vector<double>{0});
  if (spec.gains.empty()) v.Fail("gains", "must list at least one gain (0: the rule's)");
  if (std::find(spec.observers.begin(), spec.observers.end(), true) != spec.observers.end())
    for (const RobustSolution& s : spec.solutions)
      if (!s.problem_case.model.IsPaperArm())
        v.Fail("observer",
               "\"on\" needs the paper's arm (two links, joint 2 passive: the observer of eqs. 20-22 is its joint-1 "
               "observer); solution " +
                   s.id + " (case " + s.problem_case.name + ") has " + std::to_string(s.problem_case.links()) +
                   " links; allowed for it: [\"off\"]");
  for (size_t f = 0; f < spec.disturbances.size(); ++f)
    for (double m : spec.disturbances[f].magnitudes)
      for (bool on : spec.observers) {
        const std::vector<double> gains = on ? spec.gains : std::vector<double>{0};
        for (double g : gains)
          spec.settings.push_back(
              {static_cast<int>(f), m, on, on ? g : 0, SettingLabel(spec.disturbances[f], m, on, g)});
      }
  {
    std::map<std::string, int> seen;
    for (const RobustSetting& s : spec.settings)
      if (++seen[s.label] > 1) v.Fail("disturbances", "setting \"" + s.label + "\" appears twice");
  }
  if (spec.loops() > kMaxLoops)
    v.Fail("samples", "the study has " + std::to_string(spec.loops()) + " closed loops; at most " +
                          std::to_string(kMaxLoops) + " are allowed");
  return spec;
}

std::vector<double> DrawMismatch(const RobustnessSpec& spec, int solution, int sample) {
  std::mt19937_64 rng(HashStrings(
      {"robustness-mismatch", std::to_string(spec.seed), spec.solutions[solution].id, std::to_string(sample)}));
  std::vector<double> r;
  for (size_t i = 0; i < MismatchNames(spec.solutions[solution]).size(); ++i) {
    const double u = Uniform01(rng());
    r.push_back(spec.relative > 0 ? spec.relative * (2 * u - 1) : 0.0);
  }
  return r;
}

Disturbance MakeDisturbance(const RobustnessSpec& spec, int solution, const RobustSetting& setting, int sample) {
  using namespace robustness_impl;
  const DisturbanceFamily& f = spec.disturbances[setting.family];
  const double m = setting.magnitude;
  using Kind = DisturbanceTerm::Kind;
  Disturbance d;
  if (f.family == "constant") {
    d.terms.push_back({Kind::kConstant, m});
  } else if (f.family == "sinusoid") {
    DisturbanceTerm t;
    t.kind = Kind::kSinusoid;
    t.amplitude = m;
    t.omega_rad_s = f.frequency_rad_s;
    t.phase_rad = f.phase_rad;
    d.terms.push_back(t);
  } else if (f.family == "noise") {
    // K sinusoids at cutoff k / K with seeded phases, each of amplitude m sqrt(2 / K): rms m.
    std::mt19937_64 rng(HashStrings({"robustness-noise", std::to_string(spec.seed), spec.solutions[solution].id,
                                     std::to_string(setting.family), std::to_string(sample)}));
    for (int k = 1; k <= f.components; ++k) {
      DisturbanceTerm t;
      t.kind = Kind::kSinusoid;
      t.amplitude = m * std::sqrt(2.0 / f.components);
      t.omega_rad_s = f.cutoff_rad_s * k / f.components;
      t.phase_rad = 2 * M_PI * Uniform01(rng());
      d.terms.push_back(t);
    }
  } else if (f.family == "impulse") {
    DisturbanceTerm on{Kind::kStep, m}, off{Kind::kStep, -m};
    on.start_s = f.time_s;
    off.start_s = f.time_s + f.width_s;
    d.terms = {on, off};
  }
  if (m == 0) d.terms.clear();
  return d;
}

namespace robustness_impl {
namespace fs = std::filesystem;

std::vector<std::string> SamplesHeader(const RobustnessSpec& spec) {
  std::vector<std::string> h{"loop",   "solution", "optimizer", "case",     "links", "setting",
                             "family", "joint",    "magnitude", "observer", "gain",  "sample"};
  for (const std::string& n : MismatchColumns(spec)) h.push_back("r_" + n);
  h.insert(h.end(), kFigures.begin(), kFigures.end());
  h.insert(h.end(), {"status", "message"});
  return h;
}

std::string CsvLine(const std::vector<std::string>& cells) {
  std::string s;
  for (size_t i = 0; i < cells.size(); ++i) s += (i ? "," : "") + CsvField(cells[i]);
  return s + "\n";
}

struct Loop {
  int solution, setting, sample;
};
Loop Decode(const RobustnessSpec& spec, long i) {
  const long per_solution = static_cast<long>(spec.settings.size()) * spec.samples;
  return {static_cast<int>(i / per_solution), static_cast<int>((i % per_solution) / spec.samples),
          static_cast<int>(i % spec.samples)};
}

// Per solution: its problem and the rule's observer gain (or why there is none).
struct Prepared {
  std::unique_ptr<SteeringProblem> problem;
  double rule_gain = 0;
  std::string rule_error;
};

std::vector<std::string> LoopRow(const RobustnessSpec& spec, const std::vector<Prepared>& prepared, long index) {
  const Loop l = Decode(spec, index);
  const RobustSolution& sol = spec.solutions[l.solution];
  const RobustSetting& set = spec.settings[l.setting];
  const DisturbanceFamily& fam = spec.disturbances[set.family];
  const Case& c = sol.problem_case;
  const std::vector<double> r = DrawMismatch(spec, l.solution, l.sample);
  std::vector<std::string> row{std::to_string(index),
                               sol.id,
                               sol.optimizer,
                               c.name,
                               std::to_string(c.links()),
                               set.label,
                               fam.family,
                               std::to_string(fam.joint),
                               FormatNumber(set.magnitude),
                               set.observer ? "on" : "off",
                               "",
                               std::to_string(l.sample)};
  const std::vector<std::string> names = MismatchNames(sol);
  for (const std::string& column : MismatchColumns(spec)) {
    const auto it = std::find(names.begin(), names.end(), column);
    row.push_back(it == names.end() ? "" : FormatNumber(r[it - names.begin()]));
  }
  std::string status = "ok", message;
  std::vector<std::string> figures(kFigures.size());
  try {
    const Prepared& p = prepared[l.solution];
    double gain = set.gain;
    if (set.observer && gain == 0) {
      if (!p.rule_error.empty()) throw std::runtime_error(p.rule_error);
      gain = p.rule_gain;
    }
    if (set.observer) row[10] = FormatNumber(gain);
    const ChainParams plant = spec.relative > 0 ? TrueArm(sol, r) : c.model;
    const Disturbance d = MakeDisturbance(spec, l.solution, set, l.sample);
    SteeringProblem::ClosedLoopOptions o;
    o.disturbance = true;
    o.observer = set.observer;
    if (set.observer) o.gain = gain;
    o.horizon_s = spec.horizon_s;
    o.sample_dt = spec.sample_dt_s;
    o.mismatch = spec.relative > 0;
    o.disturbance_override = &d;
    o.plant_override = &plant;
    o.disturbed_joint = fam.joint;
    const SteeringProblem::ClosedLoopRun run = p.problem->SimulateClosedLoop(sol.theta, o);
    auto largest = [](const std::vector<double>& v) {
      double m = 0;
      for (double x : v) m = std::isfinite(x) ? std::max(m, std::abs(x)) : x;
      return m;
    };
    const double values[] = {largest(run.at_tf.err_q),      largest(run.at_tf.dq),      run.at_tf.ft,
                             largest(run.at_horizon.err_q), largest(run.at_horizon.dq), run.at_horizon.ft,
                             run.max_angle_error_after_tf};
    for (size_t f = 0; f < kFigures.size(); ++f) figures[f] = FormatNumber(values[f]);
    if (!run.at_tf.ok || !run.at_horizon.ok ||
        !std::all_of(std::begin(values), std::end(values), [](double x) { return std::isfinite(x); })) {
      status = "numerical_failure";
      message = "non-finite state";
    }
  } catch (const std::exception& e) {
    status = "numerical_failure";
    message = e.what();
    std::replace(message.begin(), message.end(), '\n', ' ');
    std::fill(figures.begin(), figures.end(), "");
  }
  row.insert(row.end(), figures.begin(), figures.end());
  row.push_back(status);
  row.push_back(message);
  return row;
}

double Quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  const size_t hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - lo) * (v[hi] - v[lo]);
}

std::string Tex(std::string s) {
  std::string out;
  for (char ch : s) {
    if (ch == '_' || ch == '#' || ch == '&' || ch == '%' || ch == '$') out += '\\';
    out += ch;
  }
  return out;
}

// summary.csv, summary.md and summary.tex from the complete rows (in loop order).
void WriteSummaries(const RobustnessSpec& spec, const std::vector<std::vector<std::string>>& rows,
                    const fs::path& dir) {
  const std::vector<std::string> header = SamplesHeader(spec);
  auto col = [&](const std::string& n) {
    return static_cast<int>(std::find(header.begin(), header.end(), n) - header.begin());
  };
  const int c_status = col("status"), c_gain = col("gain");
  std::vector<std::string> sh{"solution",  "optimizer", "case", "setting", "family",
                              "magnitude", "observer",  "gain", "samples", "failed"};
  for (const std::string& f : kFigures)
    for (const char* s : {"_median", "_p90", "_worst"}) sh.push_back(f + s);
  std::string csv = CsvLine(sh);
  std::string md =
      "# Robustness: " + spec.path + "\n\n" + std::to_string(spec.samples) + " samples per setting, seed " +
      std::to_string(spec.seed) + ", mismatch +-" + FormatNumber(spec.relative) + " relative, horizon " +
      FormatNumber(spec.horizon_s) +
      " s. Each cell: median / 90th percentile / worst over the samples that did not fail.\n\n"
      "| solution | setting | n | failed | angle error at tf (rad) | speed at tf (rad/s) | ft at tf | angle error at "
      "horizon (rad) | speed at horizon (rad/s) | ft at horizon |\n|---|---|---|---|---|---|---|---|---|---|\n";
  std::string tex = "% pendubench robustness: " + spec.path +
                    "\n\\begin{tabular}{llrrllllll}\n\\toprule\nsolution & setting & $n$ & "
                    "failed & $|e_q|(t_f)$ & $|\\dot q|(t_f)$ & $f_t(t_f)$ & $|e_q|(T)$ & $|\\dot q|(T)$ & $f_t(T)$ "
                    "\\\\\n\\midrule\n";
  const size_t per = spec.samples;
  for (size_t g = 0; g * per < rows.size(); ++g) {
    const auto& first = rows[g * per];
    int failed = 0;
    std::vector<std::vector<double>> values(kFigures.size());
    for (size_t k = g * per; k < (g + 1) * per && k < rows.size(); ++k) {
      if (rows[k][c_status] != "ok") {
        ++failed;
        continue;
      }
      for (size_t f = 0; f < kFigures.size(); ++f) values[f].push_back(ParseCsvNumber(rows[k][col(kFigures[f])], NAN));
    }
    std::vector<std::string> cells{first[col("solution")], first[col("optimizer")], first[col("case")],
                                   first[col("setting")],  first[col("family")],    first[col("magnitude")],
                                   first[col("observer")], first[c_gain],           std::to_string(per),
                                   std::to_string(failed)};
    std::vector<std::string> md_cells, tex_cells;
    for (size_t f = 0; f < kFigures.size(); ++f) {
      if (values[f].empty()) {
        cells.insert(cells.end(), {"", "", ""});
        md_cells.push_back("-");
        tex_cells.push_back("--");
        continue;
      }
      const double med = Quantile(values[f], 0.5), p90 = Quantile(values[f], 0.9),
                   worst = *std::max_element(values[f].begin(), values[f].end());
      cells.insert(cells.end(), {FormatNumber(med), FormatNumber(p90), FormatNumber(worst)});
      auto g3 = [](double x) { return FormatNumber(x, NumberStyle::kGeneral, 3); };
      md_cells.push_back(g3(med) + " / " + g3(p90) + " / " + g3(worst));
      tex_cells.push_back(g3(med) + "\\,/\\," + g3(p90) + "\\,/\\," + g3(worst));
    }
    csv += CsvLine(cells);
    md += "| " + first[col("solution")] + " | " + first[col("setting")] + " | " + std::to_string(per) + " | " +
          std::to_string(failed);
    tex += Tex(first[col("solution")]) + " & " + Tex(first[col("setting")]) + " & " + std::to_string(per) + " & " +
           std::to_string(failed);
    for (int f : {0, 1, 2, 3, 4, 5}) {
      md += " | " + md_cells[f];
      tex += " & " + tex_cells[f];
    }
    md += " |\n";
    tex += " \\\\\n";
  }
  tex += "\\bottomrule\n\\end{tabular}\n";
  WriteFileAtomic((dir / "summary.csv").string(), csv);
  WriteFileAtomic((dir / "summary.md").string(), md);
  WriteFileAtomic((dir / "summary.tex").string(), tex);
}

nlohmann::json ManifestJson(const RobustnessSpec& spec, const RobustnessOptions& o) {
  nlohmann::json m;
  m["command"] = o.command;
  m["spec"] = {{"path", spec.path}, {"sha256", spec.sha256}};
  m["build"] = BuildJson();
  m["git_commit"] = m["build"]["git_commit"];
  m["samples"] = spec.samples;
  m["seed"] = spec.seed;
  m["horizon_s"] = spec.horizon_s;
  m["mismatch_relative"] = spec.relative;
  m["loops"] = spec.loops();
  m["mismatch_columns"] = MismatchColumns(spec);
  nlohmann::json sols = nlohmann::json::array();
  for (const RobustSolution& s : spec.solutions)
    sols.push_back({{"id", s.id},
                    {"optimizer", s.optimizer},
                    {"case", s.problem_case.name},
                    {"links", s.problem_case.links()},
                    {"source", s.source},
                    {"resolved_sha256", ResolvedSha256(s.problem_case)},
                    {"theta", s.theta}});
  m["solutions"] = sols;
  nlohmann::json settings = nlohmann::json::array();
  for (const RobustSetting& s : spec.settings) settings.push_back(s.label);
  m["settings"] = settings;
  return m;
}

}  // namespace robustness_impl

std::string RobustnessFormatsMarkdown() {
  return "\n## Robustness folders\n\n"
         "`pendubench robustness SPEC --out DIR` writes samples.csv (one row per closed loop, in loop order:\n"
         "solution, then setting, then sample), summary.csv, summary.md and summary.tex (per solution and\n"
         "setting), and manifest.json (the spec's path and SHA-256, the build with its git commit, the\n"
         "command, the solutions with their theta, the settings, `complete`). While it runs, the rows go to\n"
         "samples.partial.csv; --resume keeps that file's complete rows. Numbers are round-trip decimal text.\n\n"
         "The spec (TOML; relative paths from the spec's folder; experiments/robustness/example.toml):\n\n"
         "| key | meaning |\n|---|---|\n"
         "| runs | a `pendubench run` folder: every row with success = 1, its case the instance (group, instance) "
         "of manifest.json's resolved_instances loaded from the suite file (checked by its SHA-256), theta its "
         "parameter columns |\n"
         "| [[solutions]] | case (a case file, or a suite file with instance = \"NAME#K\"), theta_file (as `solve "
         "--out` writes), id (default: the theta file's stem) |\n"
         "| samples, seed, horizon_s, sample_dt_s | 200, 1, 10 s (0: tf), 0.01 s by default |\n"
         "| [mismatch] relative | the true arm's parameters times 1 + r, r uniform in [-relative, relative] (at "
         "most 0.5) and drawn per (seed, solution, sample): the paper's arm's a1, a2, a3; another chain's m, L, Lc "
         "and I about the centre of mass of each link (from the case file's [[model.links]]); the series and the "
         "observer keep the nominal arm |\n"
         "| [[disturbances]] | family = none, constant, sinusoid (frequency_rad_s, phase_rad), noise (cutoff_rad_s, "
         "components K = 32: K sinusoids at cutoff k / K, seeded phases, rms the magnitude) or impulse (time_s, "
         "width_s: a rectangular pulse); magnitudes = [N m, ...]; joint = 1 (the paper's arm: 1 only) |\n"
         "| observer, gains | [\"off\"] by default; \"on\" (the paper's arm only, refused at load for a chain) "
         "at each of gains (0: the rule's c = margin a3 max abs(q2')) |\n\n"
         "| samples.csv column | meaning |\n|---|---|\n"
         "| loop | the closed loop's index: (solution x settings + setting) x samples + sample |\n"
         "| solution | CASE/LABEL/REPETITION for a runs folder's run, else the [[solutions]] id (default: the "
         "theta file's stem) |\n"
         "| optimizer | the run's or the solution file's optimizer |\n"
         "| case, links | the solution's case and its number of links |\n"
         "| setting | the family, its magnitude and parameters, the joint when not 1, the observer (\"sinusoid 0.1 w=2 "
         "observer on c=rule\") |\n"
         "| family, joint, magnitude | the disturbance: none, constant, sinusoid, noise or impulse at the joint "
         "(1-based), N m |\n"
         "| observer, gain | off or on; the observer's c (the rule's value where the spec gives 0), empty when off |\n"
         "| sample | 0..samples-1: the mismatch draw and the noise phases are seeded by (seed, solution, sample) |\n"
         "| r_a1, r_a2, r_a3 | the paper's arm's relative errors (present when a solution is on it) |\n"
         "| r_mK, r_LK, r_LcK, r_IK | another chain's relative errors of link K's m, L, Lc and I about the centre "
         "of mass, up to the widest chain; empty where a solution has no such parameter |\n"
         "| angle_error_tf, speed_tf, ft_tf | at tf: the largest abs(q_j - qd_j) (rad), the largest abs(q_j') "
         "(rad/s), ft of eq. 19 with the true arm's energy |\n"
         "| angle_error_h, speed_h, ft_h | the same at the horizon (horizon_s; tf when 0 or shorter) |\n"
         "| max_angle_error_after_tf | the largest abs(q_j - qd_j) over the samples (every sample_dt_s) in "
         "[tf, horizon] |\n"
         "| status, message | ok, or numerical_failure with the reference's reason (its figures empty) |\n\n"
         "summary.csv: solution, optimizer, case, setting, family, magnitude, observer, gain, samples, failed, "
         "then FIGURE_median, FIGURE_p90 (linear interpolation between order statistics) and FIGURE_worst (the "
         "largest) for each figure above, over the rows with status ok. summary.md and summary.tex give the same "
         "per solution and setting as median / p90 / worst, three significant digits.\n";
}

long RunRobustness(const RobustnessSpec& spec, const RobustnessOptions& o) {
  using namespace robustness_impl;
  const auto t0 = std::chrono::steady_clock::now();
  const fs::path dir(o.out);
  const fs::path samples_path = dir / "samples.csv", partial_path = dir / "samples.partial.csv",
                 manifest_path = dir / "manifest.json";
  fs::create_directories(dir);
  const FolderLock lock(dir);
  const std::vector<std::string> header = SamplesHeader(spec);
  const long total = spec.loops();
  nlohmann::json manifest = ManifestJson(spec, o);
  std::vector<std::vector<std::string>> rows(total);
  std::vector<bool> have(total, false);
  if (!o.resume) {
    for (const fs::path& p : {manifest_path, samples_path, partial_path})
      if (fs::exists(p))
        throw std::invalid_argument("--out " + o.out + ": holds a robustness study (" + p.filename().string() +
                                    "); continue it with --resume or choose another folder");
    manifest["start_time"] = Now();
  } else {
    if (!fs::exists(manifest_path))
      throw std::invalid_argument("--resume: " + manifest_path.string() + " does not exist");
    const nlohmann::json old = nlohmann::json::parse(ReadFile(manifest_path.string()));
    const bool same_spec =
        old.contains("spec") && old["spec"].contains("sha256") && old["spec"]["sha256"] == spec.sha256;
    if (!same_spec)
      throw std::invalid_argument("--resume: " + manifest_path.string() +
                                  " was written for another spec (its sha256 differs); use another --out folder");
    if (old.value("build", nlohmann::json()) != manifest["build"])
      throw std::invalid_argument("--resume: " + manifest_path.string() +
                                  " was written by another build; use another --out folder");
    manifest["start_time"] = old.value("start_time", Now());
    const fs::path from = fs::exists(samples_path) ? samples_path : partial_path;
    if (fs::exists(from)) {
      const CsvTable t = ReadCsv(from.string());
      if (t.header != header)
        throw std::invalid_argument("--resume: " + from.string() + " has another header than this spec's samples");
      for (const auto& row : t.rows) {
        const long i = std::stol(row[0]);
        if (i < 0 || i >= total)
          throw std::invalid_argument("--resume: " + from.string() + ": loop " + row[0] + " out of range");
        const Loop l = Decode(spec, i);
        if (row[1] != spec.solutions[l.solution].id || row[5] != spec.settings[l.setting].label ||
            row[11] != std::to_string(l.sample))
          throw std::invalid_argument("--resume: " + from.string() + ": loop " + row[0] + " is not this spec's");
        rows[i] = row;
        have[i] = true;
      }
    }
  }
  // The kept rows, rewritten whole (a kill may have left a truncated last line), then appends.
  {
    std::string kept = CsvLine(header);
    for (long i = 0; i < total; ++i)
      if (have[i]) kept += CsvLine(rows[i]);
    WriteFileAtomic(partial_path.string(), kept);
  }
  manifest["end_time"] = nullptr;
  manifest["complete"] = false;
  manifest["jobs"] = o.jobs;
  WriteFileAtomic(manifest_path.string(), manifest.dump(2) + "\n");

  std::vector<long> pending;
  for (long i = 0; i < total; ++i)
    if (!have[i]) pending.push_back(i);
  const long kept = total - static_cast<long>(pending.size());
  if (o.max_loops > 0 && static_cast<long>(pending.size()) > o.max_loops) pending.resize(o.max_loops);

  ThreadPool pool(o.jobs);
  std::vector<Prepared> prepared(spec.solutions.size());
  const bool rule = std::any_of(spec.settings.begin(), spec.settings.end(),
                                [](const RobustSetting& s) { return s.observer && s.gain == 0; });
  pool.ParallelFor(static_cast<int>(spec.solutions.size()), [&](int s) {
    const Case& c = spec.solutions[s].problem_case;
    prepared[s].problem = std::make_unique<SteeringProblem>(c);
    if (!rule || !c.model.IsPaperArm()) return;
    try {
      const PendubotModel arm(LumpedFromChain(c.model));
      const State<double> start{c.start_q[0], c.start_q[1], c.start_dq[0], c.start_dq[1]};
      prepared[s].rule_gain =
          ObserverGainByRule(arm, c.layout.Expand(spec.solutions[s].theta.data()), start, spec.horizon_s,
                             c.observer.margin, prepared[s].problem->reference_options());
    } catch (const std::exception& e) {
      prepared[s].rule_error = std::string("the rule's observer gain: ") + e.what();
    }
  });

  std::mutex mu;
  long done = 0, next_report = 1;
  {
    AppendFile append(partial_path.string());
    pool.ParallelFor(static_cast<int>(pending.size()), [&](int k) {
      if (o.stop != nullptr && o.stop->load()) return;
      const long i = pending[k];
      std::vector<std::string> row = LoopRow(spec, prepared, i);
      const std::string line = CsvLine(row);
      std::lock_guard<std::mutex> g(mu);
      try {
        append.Write(line);
      } catch (const std::exception& e) {
        std::cerr << "pendubench: robustness: " << e.what() << "\n";
        return;
      }
      rows[i] = std::move(row);
      have[i] = true;
      ++done;
      if (!o.quiet && done * 10 >= next_report * static_cast<long>(pending.size())) {
        std::cerr << "robustness: " << kept + done << " / " << total << " closed loops\n";
        ++next_report;
      }
    });
  }
  const long missing = std::count(have.begin(), have.end(), false);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (missing == 0) {
    std::string csv = CsvLine(header);
    for (const auto& row : rows) csv += CsvLine(row);
    WriteFileAtomic(samples_path.string(), csv);
    fs::remove(partial_path);
    WriteSummaries(spec, rows, dir);
    manifest["end_time"] = Now();
    manifest["complete"] = true;
  }
  manifest["last_wall_s"] = wall;
  manifest["last_loops_run"] = done;
  WriteFileAtomic(manifest_path.string(), manifest.dump(2) + "\n");
  if (!o.quiet) {
    long failed = 0;
    for (const auto& row : rows)
      if (!row.empty() && row[row.size() - 2] != "ok") ++failed;
    std::cout << "robustness: " << total - missing << " / " << total << " closed loops (" << done << " run now, "
              << kept << " kept), " << failed << " failed, " << FormatNumber(wall, NumberStyle::kFixed, 2)
              << " s wall, " << o.jobs << " jobs\n";
    std::cout << (missing == 0 ? "wrote " + (dir / "samples.csv").string() + ", summary.csv, summary.md, summary.tex"
                               : std::to_string(missing) + " closed loops missing: continue with --resume")
              << "\n";
  }
  return missing;
}

}  // namespace pendubench
