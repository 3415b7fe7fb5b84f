#include "experiments/suite/manifest.h"

#include <unistd.h>

#include "experiments/cli/build_info.h"
#include "experiments/suite/instances.h"
#include "experiments/suite/run_list.h"

namespace pendubench {

namespace {

// How the instances a manifest records differ from the suite's ("" when their names and hashes
// agree), for a message.
std::string InstancesDiffer(const nlohmann::json& recorded, const Suite& suite) {
  if (!recorded.is_array() || recorded.size() != suite.instances.size())
    return "records " + std::to_string(recorded.is_array() ? recorded.size() : 0) + " instances, the suite now has " +
           std::to_string(suite.instances.size());
  for (size_t i = 0; i < suite.instances.size(); ++i) {
    const Case& c = suite.instances[i].problem_case;
    if (!recorded[i].is_object() || recorded[i].value("name", std::string()) != c.name ||
        recorded[i].value("sha256", std::string()) != ResolvedSha256(c))
      return "records instance " + std::to_string(i + 1) + " (" + c.name +
             ") with other resolved start, target or model than the suite now gives it";
  }
  return "";
}

}  // namespace

nlohmann::json VariantsJson(const Suite& suite) {
  nlohmann::json variants = nlohmann::json::array();
  for (const OptimizerVariant& v : suite.variants) {
    nlohmann::json j = {{"label", v.label},
                        {"optimizer", v.optimizer},
                        {"options", v.options},
                        {"seed_independent", v.seed_independent},
                        {"repetitions", v.RepetitionsIn(suite.repetitions)}};
    if (v.max_cost) j["max_cost"] = *v.max_cost;
    if (!v.cases.empty()) j["cases"] = v.cases;
    variants.push_back(std::move(j));
  }
  return variants;
}

// What built this binary; --resume compares it with the manifest's.
nlohmann::json BuildJson() {
  const BuildInfo& b = GetBuildInfo();
  return {{"version", b.version},     {"compiler", b.compiler},
          {"flags", b.flags},         {"build_type", b.build_type},
          {"libraries", b.libraries}, {"git_commit", b.git_commit},
          {"git_dirty", b.git_dirty}, {"git_diff_sha256", b.git_diff_sha256}};
}

nlohmann::json Manifest(const Suite& suite, const RunnerOptions& o, const std::string& start, int total_runs) {
  nlohmann::json m;
  const BuildInfo& b = GetBuildInfo();
  char host[256] = "";
  ::gethostname(host, sizeof host - 1);
  m["suite"] = {
      {"path", suite.path}, {"name", suite.name}, {"sha256", suite.sha256}, {"description", suite.description}};
  m["case_files"] = suite.case_files;
  m["git_commit"] = b.git_commit;  // of the binary that ran (embedded at build time)
  m["git_dirty"] = b.git_dirty;
  m["build"] = BuildJson();
  m["host"] = host;
  m["command"] = o.command_line;
  m["start_time"] = start;
  m["end_time"] = nullptr;
  m["shard"] = o.shard.ToString();
  m["jobs"] = o.jobs;
  m["budget"] = {{"max_cost", suite.max_cost}, {"max_wall_s", suite.max_wall_s}};
  if (suite.max_cost_per_parameter > 0) m["budget"]["max_cost_per_parameter"] = suite.max_cost_per_parameter;
  m["targets"] = suite.targets;
  m["bootstrap"] = suite.bootstrap;
  m["repetitions"] = suite.repetitions;
  m["seeds"] = suite.numbered_seeds ? "numbered" : "hashed";
  m["instances"] = suite.instances.size();
  m["resolved_instances"] = InstancesJson(suite);  // every instance's start, target and model, hashed
  m["variants"] = VariantsJson(suite);
  m["runs_csv"] = RecordColumnsOf(suite).Schema();  // the columns of runs.csv: name, type, unit, meaning, role
  if (!o.labels.empty()) m["labels"] = o.labels;
  m["runs"] = {{"suite_total", total_runs}};
  return m;
}

void CheckResumable(const nlohmann::json& m, const std::string& manifest_path, const Suite& suite,
                    const RunnerOptions& o) {
  const std::string hash = m.value("/suite/sha256"_json_pointer, std::string());
  if (hash != suite.sha256)
    throw std::invalid_argument("--resume: " + manifest_path + " was written for a suite file with SHA-256 " + hash +
                                ", but " + suite.path + " now has " + suite.sha256 +
                                "; the suite changed, so run it into a new --out folder");
  if (m.contains("case_files") && m["case_files"] != nlohmann::json(suite.case_files))
    throw std::invalid_argument("--resume: a case file of the suite changed since " + manifest_path +
                                " was written (see its case_files hashes); run the suite into a new --out folder");
  if (m.contains("variants") && m["variants"] != VariantsJson(suite))
    throw std::invalid_argument("--resume: " + manifest_path +
                                " lists other optimizer variants than this run; "
                                "run it into a new --out folder");
  // A manifest from before resolved_instances was recorded has no such key: the suite, case file
  // and build checks pin its instances.
  if (m.contains("resolved_instances")) {
    const std::string differ = InstancesDiffer(m["resolved_instances"], suite);
    if (!differ.empty())
      throw std::invalid_argument("--resume: " + manifest_path + " " + differ +
                                  " (see its resolved_instances); run the suite into a new --out folder");
  }
  if (m.value("build", nlohmann::json()) != BuildJson())
    throw std::invalid_argument("--resume: " + manifest_path + " was written by another build (git " +
                                m.value("/build/git_commit"_json_pointer, std::string("?")) +
                                ") than this binary (git " + GetBuildInfo().git_commit +
                                (GetBuildInfo().git_dirty ? ", modified" : "") +
                                "); finish it with that build, or run the suite into a new --out folder");
  if (m.value("shard", std::string()) != o.shard.ToString())
    throw std::invalid_argument("--resume: " + manifest_path + " is for shard " + m.value("shard", std::string()) +
                                ", not " + o.shard.ToString());
}

}  // namespace pendubench
