#include "experiments/analysis/export.h"

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "core/format.h"
#include "experiments/cli/build_info.h"
#include "experiments/io/files.h"
#include "experiments/record/csv.h"
#include "experiments/suite/suite.h"

namespace pendubench {
namespace {

namespace fs = std::filesystem;

// Letters, digits, '_', '-', '.'; anything else (a generated case's '#') becomes '_'.
std::string FileName(std::string s) {
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c)) && c != '_' && c != '-' && c != '.') c = '_';
  return s;
}

int Column(const CsvTable& t, const std::string& name, const std::string& path) {
  const int c = t.Column(name);
  if (c < 0) throw std::invalid_argument("export: " + path + ": no column '" + name + "'");
  return c;
}

double Number(const std::string& s) { return s.empty() ? 0.0 : std::stod(s); }

// Each problem's ("FAMILY#K") free parameter names in theta's order: from the manifest's resolved
// instances, or, in a manifest older than that key, from the suite file it names when that file
// still has the recorded SHA-256.
std::map<std::string, std::vector<std::string>> FreeParameters(const nlohmann::json& manifest,
                                                               const std::string& where) {
  std::map<std::string, std::vector<std::string>> out;
  auto key = [](const std::string& family, int instance) { return family + "#" + std::to_string(instance); };
  for (const auto& inst : manifest.value("resolved_instances", nlohmann::json::array()))
    if (inst.contains("free_parameters"))
      out[key(inst.value("family", std::string()), inst.value("instance", 0))] =
          inst["free_parameters"].get<std::vector<std::string>>();
  if (!out.empty()) return out;
  const std::string path = manifest.value("/suite/path"_json_pointer, std::string()),
                    sha = manifest.value("/suite/sha256"_json_pointer, std::string());
  Suite suite;
  try {
    suite = LoadSuite(path);
  } catch (const std::exception& e) {
    throw std::invalid_argument("export: " + where + " records no free parameters and its suite file " + path +
                                " cannot be read (" + e.what() + ")");
  }
  if (suite.sha256 != sha)
    throw std::invalid_argument("export: " + where + " records no free parameters and its suite file " + path +
                                " has changed since (SHA-256 " + suite.sha256 + ", recorded " + sha + ")");
  for (const SuiteInstance& s : suite.instances) out[key(s.family, s.instance)] = s.problem_case.layout.free_names();
  return out;
}

struct Run {
  const std::vector<std::string>* row;
  std::vector<std::pair<long, double>> trace;  // (cost, best-so-far ft)
};

}  // namespace

ExportOutcome ExportIoh(const std::string& dir_text, const std::string& out_text) {
  const fs::path dir(dir_text), out(out_text);
  for (const char* f : {"runs.csv", "trace.csv", "manifest.json"})
    if (!fs::exists(dir / f)) throw std::invalid_argument("export: " + (dir / f).string() + ": missing");
  if (fs::exists(out) && !fs::is_empty(out))
    throw std::invalid_argument("export: " + out.string() + " is not empty; choose a new --out folder");
  nlohmann::json manifest;
  try {
    std::ifstream in(dir / "manifest.json");
    manifest = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw std::invalid_argument("export: " + (dir / "manifest.json").string() + ": " + e.what());
  }
  const std::string runs_path = (dir / "runs.csv").string(), trace_path = (dir / "trace.csv").string();
  const CsvTable runs = ReadCsv(runs_path), trace = ReadCsv(trace_path);
  const int c_run = Column(runs, "run", runs_path), c_case = Column(runs, "case", runs_path),
            c_instance = Column(runs, "instance", runs_path), c_label = Column(runs, "label", runs_path),
            c_optimizer = Column(runs, "optimizer", runs_path), c_dim = Column(runs, "dimension", runs_path),
            c_cost = Column(runs, "cost", runs_path), c_ft = Column(runs, "ft", runs_path),
            c_verified = Column(runs, "verified_ft", runs_path), c_success = Column(runs, "success", runs_path);
  const std::map<std::string, std::vector<std::string>> free =
      FreeParameters(manifest, (dir / "manifest.json").string());
  const int t_run = Column(trace, "run", trace_path), t_cost = Column(trace, "cost", trace_path),
            t_ft = Column(trace, "ft", trace_path);

  std::map<int, std::vector<std::pair<long, double>>> traces;
  for (const auto& t : trace.rows) traces[std::stoi(t[t_run])].push_back({std::stol(t[t_cost]), std::stod(t[t_ft])});

  // Families in order of first appearance; runs grouped by (label, family, dimension) in run order.
  std::map<std::string, int> function_id;
  std::vector<std::string> labels;
  std::map<std::string, std::string> optimizer_of;
  std::map<std::string, std::map<std::string, std::map<int, std::vector<Run>>>> groups;
  ExportOutcome outcome;
  for (const auto& row : runs.rows) {
    const std::string& family = row[c_case];
    function_id.emplace(family, static_cast<int>(function_id.size()) + 1);
    if (!optimizer_of.count(row[c_label])) labels.push_back(row[c_label]);
    optimizer_of[row[c_label]] = row[c_optimizer];
    auto it = traces.find(std::stoi(row[c_run]));
    if (it == traces.end() || it->second.empty()) {
      ++outcome.skipped;
      continue;
    }
    groups[row[c_label]][family][std::stoi(row[c_dim])].push_back({&row, it->second});
    ++outcome.runs;
  }

  const std::string suite = manifest.value("/suite/name"_json_pointer, std::string("?"));
  const long max_cost = manifest.value("/budget/max_cost"_json_pointer, 0L);
  const long per_parameter = manifest.value("/budget/max_cost_per_parameter"_json_pointer, 0L);
  for (const std::string& label : labels) {
    const fs::path algorithm_dir = out / FileName(label);
    for (const auto& [family, by_dim] : groups[label]) {
      const int fid = function_id.at(family);
      const std::string stem = "f" + std::to_string(fid) + "_" + FileName(family);
      nlohmann::json j;
      j["version"] = "pendubench " + GetBuildInfo().version;
      j["suite"] = suite;
      j["function_id"] = fid;
      j["function_name"] = FileName(family);
      j["maximization"] = false;
      j["algorithm"] = {{"name", label}, {"info", "optimizer " + optimizer_of[label]}};
      j["experiment_attributes"] = nlohmann::json::array(
          {{{"optimizer", optimizer_of[label]}},
           {{"budget_cost", std::to_string(per_parameter > 0 ? per_parameter * by_dim.begin()->first : max_cost)}},
           {{"evaluations", "rollout cost: rollouts + (n + 1) derivative rollouts"}},
           {{"raw_y", "best-so-far ft (eq. 19), fast integrator"}}});
      j["run_attributes"] = {"verified_ft", "success"};
      j["attributes"] = {"evaluations", "raw_y"};
      j["scenarios"] = nlohmann::json::array();
      for (const auto& [dim, list] : by_dim) {
        const std::string dat =
            "data_" + stem + "/IOHprofiler_f" + std::to_string(fid) + "_DIM" + std::to_string(dim) + ".dat";
        std::string text;
        nlohmann::json scenario = {{"dimension", dim}, {"path", dat}, {"runs", nlohmann::json::array()}};
        for (const Run& r : list) {
          const auto& row = *r.row;
          text += "evaluations raw_y\n";
          for (const auto& [cost, ft] : r.trace) text += std::to_string(cost) + " " + FormatNumber(ft) + "\n";
          // The best point was found at the first trace point with the final ft.
          const double best_ft = r.trace.back().second;
          long best_evals = r.trace.back().first;
          for (const auto& [cost, ft] : r.trace)
            if (ft == best_ft) {
              best_evals = cost;
              break;
            }
          // x: the free parameters, in theta's order (the run's dimension of them).
          std::vector<double> x;
          const auto names = free.find(family + "#" + row[c_instance]);
          if (names != free.end())
            for (const std::string& name : names->second)
              if (const int c = runs.Column(name); c >= 0 && !row[c].empty()) x.push_back(std::stod(row[c]));
          if (!x.empty() && static_cast<int>(x.size()) != std::stoi(row[c_dim]))
            throw std::invalid_argument("export: " + runs_path + ": run " + row[c_run] + " has " +
                                        std::to_string(x.size()) + " free parameter values for dimension " +
                                        row[c_dim]);
          scenario["runs"].push_back(
              {{"instance", std::max(1, std::stoi(row[c_instance]))},
               {"evals", row[c_cost].empty() ? r.trace.back().first : std::stol(row[c_cost])},
               {"best", {{"evals", best_evals}, {"y", row[c_ft].empty() ? best_ft : Number(row[c_ft])}, {"x", x}}},
               {"verified_ft", row[c_verified].empty() ? nullptr : nlohmann::json(Number(row[c_verified]))},
               {"success", Number(row[c_success])}});
        }
        fs::create_directories((algorithm_dir / dat).parent_path());
        WriteFileAtomic((algorithm_dir / dat).string(), text);
        outcome.files.push_back((algorithm_dir / dat).string());
        j["scenarios"].push_back(std::move(scenario));
      }
      const fs::path json_path = algorithm_dir / ("IOHprofiler_" + stem + ".json");
      WriteFileAtomic(json_path.string(), j.dump(1, '\t') + "\n");
      outcome.files.push_back(json_path.string());
    }
  }
  return outcome;
}

}  // namespace pendubench
