// pendubench: the command-line entry point. Bad input (a case file, an option, a flag) prints one
// line on stderr and exits with code 2; a failure while running exits with code 1.
#include <iostream>

#include "experiments/cli/build_info.h"
#include "experiments/cli/commands.h"

int main(int argc, char** argv) {
  CLI::App app{"pendubench: rest-to-rest steering of the planar Pendubot, and optimizers compared on it"};
  app.require_subcommand(1);
  app.set_version_flag("--version", [] {
    const auto& b = pendubench::GetBuildInfo();
    return "pendubench " + b.version + " (" + b.compiler + ", " + b.build_type + "; " + b.libraries + ")";
  });
  pendubench::AddSimulateCommand(app);
  pendubench::AddSolveCommand(app);
  pendubench::AddOptimizersCommand(app);
  pendubench::AddRunCommands(app);
  pendubench::AddPaperCommand(app);
  pendubench::AddOptimalCommand(app);
  pendubench::AddExportCommand(app);
  pendubench::AddInstancesCommand(app);
  pendubench::AddFormatsCommand(app);
  pendubench::AddRobustnessCommand(app);
  try {
    app.parse(argc, argv);
    // A report lost on the way out (a full disk, a closed pipe) is a failure, not a success.
    std::cout.flush();
    if (!std::cout) {
      std::cerr << "pendubench: error: cannot write to standard output\n";
      return 1;
    }
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);
    if (dynamic_cast<const CLI::RuntimeError*>(&e)) return e.get_exit_code();  // e.g. 130 after Ctrl-C
    std::cerr << "pendubench: " << e.what() << "\n";
    return 2;
  } catch (const std::invalid_argument& e) {
    std::cerr << "pendubench: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "pendubench: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
