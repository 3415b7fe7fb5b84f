// `pendubench instances SUITE`: every instance of a suite as the loader resolves it (listed cases
// and generated ones), so that a generated target can be seen, checked and run by name.
#include <algorithm>
#include <iostream>
#include <memory>

#include "core/format.h"
#include "experiments/cli/commands.h"
#include "experiments/suite/instances.h"
#include "experiments/suite/suite.h"

namespace pendubench {
namespace {

// Angles for reading, not for reading back (--json has the round-trip values); each right-aligned
// to the width of -3.1416 so that a column's signs line up.
std::string Angles(const std::vector<double>& q) {
  std::vector<std::string> parts;
  for (double v : q) {
    const std::string t = FormatNumber(v, NumberStyle::kFixed, 4);
    parts.push_back(std::string(t.size() < 7 ? 7 - t.size() : 0, ' ') + t);
  }
  return Join(parts, " ");
}

std::string InstanceTable(const Suite& suite) {
  std::vector<std::vector<std::string>> rows = {
      {"name", "group", "links", "passive", "target q (rad)", "start q (rad)"}};
  for (const SuiteInstance& s : suite.instances) {
    const Case& c = s.problem_case;
    std::vector<std::string> passive;
    for (int j : c.model.passive) passive.push_back(std::to_string(j));
    rows.push_back(
        {c.name, s.group, std::to_string(c.links()), Join(passive, ","), Angles(c.target_q), Angles(c.start_q)});
  }
  std::vector<size_t> width(rows[0].size(), 0);
  for (const auto& r : rows)
    for (size_t k = 0; k < r.size(); ++k) width[k] = std::max(width[k], r[k].size());
  std::string out;
  for (const auto& r : rows) {
    std::string line;
    for (size_t k = 0; k < r.size(); ++k)
      line += r[k] + (k + 1 < r.size() ? std::string(width[k] - r[k].size() + 2, ' ') : "");
    out += line + "\n";
  }
  return out;
}

}  // namespace

void AddInstancesCommand(CLI::App& app) {
  struct Args {
    std::string suite_file;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "instances", "list a suite's instances (listed cases and generated ones) with their resolved start and target");
  cmd->add_option("suite", args->suite_file, "suite file (TOML)")->required();
  cmd->add_flag("--json", args->json,
                "print every instance resolved (model, start, target, SHA-256 of those numbers) as one JSON object");
  cmd->footer(
      "Any instance can be run by name: `simulate SUITE --instance NAME#K`, and likewise solve and optimal.\n"
      "The same list, with the hashes, is the `resolved_instances` key of a run's manifest.json.");
  cmd->callback([args] {
    const Suite suite = LoadSuite(args->suite_file);
    if (args->json) {
      const nlohmann::json j = {
          {"suite", suite.name}, {"path", suite.path}, {"sha256", suite.sha256}, {"instances", InstancesJson(suite)}};
      std::cout << j.dump() << "\n";
      return;
    }
    std::cout << "suite " << suite.name << " (" << suite.path << "): " << suite.instances.size() << " instances\n"
              << InstanceTable(suite);
  });
}

}  // namespace pendubench
