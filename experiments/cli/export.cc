// `pendubench export DIR --format ioh --out OUT`: a run folder in another tool's layout.
#include <iostream>
#include <memory>

#include "experiments/analysis/export.h"
#include "experiments/cli/commands.h"

namespace pendubench {

void AddExportCommand(CLI::App& app) {
  struct Args {
    std::string dir, format, out;
  };
  auto a = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("export", "write a run folder in another tool's layout (IOHprofiler)");
  cmd->add_option("dir", a->dir, "folder with runs.csv, trace.csv, manifest.json")->required();
  cmd->add_option("--format", a->format, "ioh: IOHexperimenter v2 analyzer files, for IOHanalyzer")
      ->required()
      ->check(CLI::IsMember({"ioh"}));
  cmd->add_option("--out", a->out, "output folder (new or empty)")->required();
  cmd->callback([a] {
    const ExportOutcome r = ExportIoh(a->dir, a->out);
    std::cerr << "export: " << r.runs << " runs (" << r.skipped << " without a trace left out), " << r.files.size()
              << " files in " << a->out << "\n";
  });
}

}  // namespace pendubench
