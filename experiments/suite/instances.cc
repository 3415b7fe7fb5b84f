#include "experiments/suite/instances.h"

#include <stdexcept>
#include <vector>

#include "core/fidelity.h"
#include "core/format.h"
#include "core/toml_view.h"

namespace pendubench {
namespace {

std::string Numbers(const double* v, size_t n) {
  std::vector<std::string> parts;
  for (size_t i = 0; i < n; ++i) parts.push_back(FormatNumber(v[i]));
  return Join(parts, ",");
}
std::string Numbers(const std::vector<double>& v) { return Numbers(v.data(), v.size()); }

// The suite's names, a generator's run of instances shortened to FAMILY#1..#N: a message stays one
// readable line for a suite of thousands of instances.
std::string NameList(const Suite& suite) {
  std::vector<std::string> parts;
  for (size_t i = 0; i < suite.instances.size(); ++i) {
    const SuiteInstance& s = suite.instances[i];
    if (s.instance == 0) {
      parts.push_back(s.problem_case.name);
      continue;
    }
    size_t last = i;
    while (last + 1 < suite.instances.size() && suite.instances[last + 1].family == s.family &&
           suite.instances[last + 1].instance > 0)
      ++last;
    parts.push_back(s.problem_case.name +
                    (last > i ? "..#" + std::to_string(suite.instances[last].instance) : std::string()));
    i = last;
  }
  return Join(parts, ", ");
}

}  // namespace

std::string ResolvedText(const Case& c) {
  const ChainParams& m = c.model;
  std::vector<std::string> passive, rows;
  for (int j : m.passive) passive.push_back(std::to_string(j));
  for (int i = 0; i < m.links; ++i) rows.push_back(Numbers(m.mu[i].data(), m.links));
  return "links=" + std::to_string(m.links) + "\npassive=" + Join(passive, ",") + "\nmu=" + Join(rows, ";") +
         "\nlength_m=" + Numbers(m.length_m.data(), m.links) + "\nstart_q=" + Numbers(c.start_q) +
         "\nstart_dq=" + Numbers(c.start_dq) + "\ntarget_q=" + Numbers(c.target_q) + "\n";
}

std::string ResolvedSha256(const Case& c) { return Sha256Hex(ResolvedText(c)); }

nlohmann::json InstanceJson(const SuiteInstance& inst) {
  const Case& c = inst.problem_case;
  const ChainParams& m = c.model;
  nlohmann::json mu = nlohmann::json::array();
  for (int i = 0; i < m.links; ++i) mu.push_back(std::vector<double>(m.mu[i].begin(), m.mu[i].begin() + m.links));
  nlohmann::json j = {{"name", c.name},
                      {"group", inst.group},
                      {"family", inst.family},
                      {"instance", inst.instance},
                      {"links", m.links},
                      {"passive", m.passive},
                      {"mu", mu},
                      {"length_m", std::vector<double>(m.length_m.begin(), m.length_m.begin() + m.links)},
                      {"start_q", c.start_q},
                      {"start_dq", c.start_dq},
                      {"target_q", c.target_q},
                      {"free_parameters", c.layout.free_names()},  // theta's entries by name, in order
                      {"sha256", ResolvedSha256(c)}};
  if (inst.repetitions) j["repetitions"] = *inst.repetitions;  // its generator's runs per variant
  if (!inst.arm_links.empty()) {
    nlohmann::json links = nlohmann::json::array();
    for (const LinkParams& l : inst.arm_links)
      links.push_back({{"m", l.m}, {"L", l.l}, {"Lc", l.lc}, {"I", l.i}, {"inertia_about", "com"}});
    j["links_drawn"] = links;
  }
  const FidelityChoice f = ChooseFidelity(c);  // the fast integrator's steps its runs take
  j["steps"] = f.steps;
  j["fidelity"] = f.Describe();
  return j;
}

nlohmann::json InstancesJson(const Suite& suite) {
  nlohmann::json out = nlohmann::json::array();
  for (const SuiteInstance& inst : suite.instances) out.push_back(InstanceJson(inst));
  return out;
}

const SuiteInstance& FindInstance(const Suite& suite, const std::string& name) {
  for (const SuiteInstance& i : suite.instances)
    if (i.problem_case.name == name) return i;
  throw std::invalid_argument(suite.path + ": --instance '" + name + "': no such instance; the suite has " +
                              NameList(suite));
}

Case LoadCaseOrInstance(const std::string& file, const std::string& instance) {
  if (instance.empty()) {
    try {
      return LoadCase(file);
    } catch (const std::invalid_argument& e) {
      // A suite file given where a case file goes fails on the first suite key, which says nothing
      // about the fix: say which file it is and what to add.
      bool suite = false;
      try {
        const toml::table t = ParseTomlFile(file, "case");
        suite = t.contains("optimizers") && t.contains("budget");
      } catch (const std::invalid_argument&) {
      }
      if (suite)
        throw std::invalid_argument(file +
                                    ": a suite file, not a case file; give --instance NAME (`pendubench "
                                    "instances " +
                                    file + "` lists them)");
      throw;
    }
  }
  Suite suite;
  try {
    suite = LoadSuite(file);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("--instance " + instance + " needs a suite file: " + e.what());
  }
  return FindInstance(suite, instance).problem_case;
}

}  // namespace pendubench
