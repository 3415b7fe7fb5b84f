// Files pendubench reads and writes outside the suite runner: terminal reports as JSON, trajectory
// CSV, solution files (TOML). Every write goes to a temporary file renamed into place, so a failed
// command never leaves a partial file behind.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/format.h"
#include "core/problem.h"
#include "experiments/io/theta_input.h"
#include "optimizers/optimizer.h"

namespace pendubench {

// Keys: q1..qn, dq1..dqn, E, ft, err_q1..err_qn, tf_s, peak_torque_nm, effort, integrator, ok.
nlohmann::json ReportJson(const TerminalReport& report);
// Human-readable multi-line terminal report.
std::string ReportText(const TerminalReport& report, const Case& c);

// Writes content to path atomically (temporary file in the same folder, then rename). Refuses to
// replace anything but a regular file (a directory, a device, a symlink); throws std::runtime_error
// naming the file and the reason, and leaves no temporary file behind.
void WriteFileAtomic(const std::string& path, const std::string& content);

// Checks, before any work, that `path` can be written as a file: if it exists it is a regular file
// (not a directory, a device or a symlink), and its folder exists or can be created and is writable.
// Throws std::invalid_argument starting with "FLAG PATH: " (exit code 2).
void CheckOutputFile(const std::string& path, const std::string& flag);
// The same for an output folder: it exists as a folder (a symlink to one is fine) or can be created.
void CheckOutputFolder(const std::string& path, const std::string& flag);

// Columns: t_s, q1..qn, dq1..dqn, tauj_nm for each active joint j, for the paper's arm (two links,
// joint 2 passive) d1_nm, d_hat1_nm, d_hat2_nm (the disturbance and the observer's estimates), then
// energy_j and momentum (about joint 1). For the Pendubot: t_s, q1, q2, dq1, dq2, tau1_nm, d1_nm, ...
std::string TrajectoryCsv(const std::vector<Sample>& samples, const SteeringProblem& problem);

// A solution file (TOML, written by toml++): the case, how it was found, every harmonic parameter
// by name (fixed ones too, also listed in `fixed`) and the verified report.
std::string SolutionToml(const Case& c, const std::string& optimizer, uint64_t seed, std::span<const double> theta,
                         const TerminalReport& verified);
// theta as a JSON object keyed by parameter name, fixed ones included.
nlohmann::json ThetaJson(const ControllerLayout& layout, std::span<const double> theta);
nlohmann::json ResultJson(const Result& r, const ControllerLayout& layout);
// A closed-loop run (SteeringProblem::SimulateClosedLoop) without its samples: disturbance, observer
// (gain and where it came from), mismatch, horizon, the report at the horizon and the largest angle
// error after tf (`simulate --json`'s closed_loop, Python's simulate_closed_loop).
nlohmann::json ClosedLoopJson(const Case& c, const SteeringProblem::ClosedLoopRun& run);

}  // namespace pendubench
