#include "experiments/suite/merge.h"

#include <filesystem>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <utility>

#include "experiments/io/files.h"
#include "experiments/record/run_record.h"
#include "experiments/suite/folder.h"
#include "experiments/suite/sorted_rows.h"

namespace pendubench {

namespace fs = std::filesystem;

void MergeRuns(const std::vector<std::string>& dirs, const std::string& out_dir) {
  if (dirs.empty()) throw std::invalid_argument("merge: give at least one folder");
  const fs::path out(out_dir);
  if (fs::exists(out / "runs.csv"))
    throw std::invalid_argument("merge: " + (out / "runs.csv").string() + " exists; choose an empty --out folder");
  nlohmann::json first;
  std::string header;
  std::vector<std::string> runs_files, trace_files;
  std::map<int, size_t> seen;  // run index -> the folder it came from
  std::vector<std::string> shards;
  long completed = 0;
  for (const std::string& d : dirs) {
    const fs::path p(d);
    nlohmann::json m;
    try {
      m = nlohmann::json::parse(ReadFile((p / "manifest.json").string()));
    } catch (const std::exception& e) {
      throw std::invalid_argument("merge: " + (p / "manifest.json").string() + ": " + e.what());
    }
    const std::string hash = m.value("/suite/sha256"_json_pointer, std::string());
    if (first.is_null()) {
      first = m;
    } else if (hash != first.value("/suite/sha256"_json_pointer, std::string())) {
      throw std::invalid_argument("merge: " + d + " ran a different suite file (SHA-256 " + hash + ") than " + dirs[0]);
    } else if (m.contains("resolved_instances") && first.contains("resolved_instances") &&
               m["resolved_instances"] != first["resolved_instances"]) {
      throw std::invalid_argument("merge: " + d + " resolved the suite's instances to other numbers than " + dirs[0] +
                                  " (see their manifests' resolved_instances)");
    } else {  // another folder of the same suite file may have run added variants (the Python runner's)
      for (const auto& v : m.value("variants", nlohmann::json::array()))
        if (std::find(first["variants"].begin(), first["variants"].end(), v) == first["variants"].end())
          first["variants"].push_back(v);
      first["runs"]["suite_total"] =
          std::max(first.value("/runs/suite_total"_json_pointer, 0L), m.value("/runs/suite_total"_json_pointer, 0L));
    }
    shards.push_back(m.value("shard", std::string("?")));
    // Checked here, row by row, before anything is written; the rows are sorted below.
    const std::string runs_file = (p / "runs.csv").string(), trace_file = (p / "trace.csv").string();
    const std::string first_line = FirstLine(runs_file);
    if (first_line.empty()) throw std::invalid_argument("merge: " + d + "/runs.csv: empty");
    if (header.empty()) header = first_line;
    if (first_line != header) throw std::invalid_argument("merge: " + d + "/runs.csv: header differs from " + dirs[0]);
    bool first = true;
    ForEachCompleteLine(runs_file, [&](const std::string& line) {
      if (std::exchange(first, false)) return;
      const int idx = RunIndexOf(line);
      if (const auto [at, fresh] = seen.emplace(idx, runs_files.size()); !fresh)
        throw std::invalid_argument("merge: run " + std::to_string(idx) + " appears in both " + dirs[at->second] +
                                    " and " + d);
      ++completed;
    });
    if (!fs::exists(trace_file)) throw std::runtime_error("cannot read " + trace_file);
    runs_files.push_back(runs_file);
    trace_files.push_back(trace_file);
  }
  fs::create_directories(out);
  WriteSortedRows(runs_files, header, (out / "runs.csv").string());
  WriteSortedRows(trace_files, kTraceCsvHeader, (out / "trace.csv").string());
  first["shard"] = "merged";
  first["merged_from"] = dirs;
  first["merged_shards"] = shards;
  first["runs"]["completed"] = completed;
  first["runs"].erase("shard");
  first["runs"].erase("this_invocation");
  first.erase("labels");
  const long total = first.value("/runs/suite_total"_json_pointer, 0L);
  if (completed < total)
    std::cerr << "merge: " << completed << " of " << total << " runs present (" << total - completed << " missing)\n";
  WriteFileAtomic((out / "manifest.json").string(), first.dump(2) + "\n");
}

}  // namespace pendubench
