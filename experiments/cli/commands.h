// The subcommands of the `pendubench` binary. Each Add...Command registers one subcommand on the
// app; its callback runs the command. Bad input throws std::invalid_argument (exit code 2).
#pragma once

#include <CLI/CLI.hpp>

namespace pendubench {

void AddSimulateCommand(CLI::App& app);    // simulate.cc
void AddSolveCommand(CLI::App& app);       // solve.cc
void AddOptimizersCommand(CLI::App& app);  // solve.cc
void AddRunCommands(CLI::App& app);        // run.cc: run, report, merge
void AddPaperCommand(CLI::App& app);       // paper.cc
void AddOptimalCommand(CLI::App& app);     // optimal.cc
void AddExportCommand(CLI::App& app);      // export.cc
void AddInstancesCommand(CLI::App& app);   // instances.cc
void AddFormatsCommand(CLI::App& app);     // formats.cc
void AddRobustnessCommand(CLI::App& app);  // robustness.cc

}  // namespace pendubench
