// Files pendubench reads and writes outside the suite runner: terminal reports as JSON, trajectory
// CSV, solution files (TOML). Every write goes to a temporary file renamed into place, so a failed
// command never leaves a partial file behind.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/format.h"
#include "core/problem.h"
#include "optimizers/optimizer.h"

namespace pendubench {


// Keys: q1, q2, dq1, dq2, E, ft, err_q1, err_q2, tf_s, peak_torque_nm, effort, integrator, ok.
nlohmann::json ReportJson(const TerminalReport& report);
// Human-readable multi-line terminal report.
std::string ReportText(const TerminalReport& report, const Case& c);

// Writes content to path atomically (temporary file in the same folder, then rename).
void WriteFileAtomic(const std::string& path, const std::string& content);

// Columns: t_s, q1, q2, dq1, dq2, tau1_nm, d1_nm, d_hat1_nm, d_hat2_nm, energy_j, momentum.
std::string TrajectoryCsv(const std::vector<Sample>& samples, const PendubotModel& model);
// The same for an n-link chain: t_s, q1..qn, dq1..dqn, tau1_nm..taun_nm, energy_j, momentum.
std::string ChainTrajectoryCsv(const std::vector<ChainSample>& samples, const ChainSteering& chain);

// A solution file (TOML, written by toml++): the case, how it was found, every harmonic parameter
// by name (fixed ones too, also listed in `fixed`) and the verified report.
std::string SolutionToml(const Case& c, const std::string& optimizer, uint64_t seed, std::span<const double> theta,
                         const TerminalReport& verified);
// Reads [theta] of a solution file; fixed parameters may be omitted or must equal the case's.
// Throws InputError naming the file and key.
std::vector<double> ReadSolutionTheta(const std::string& path, const ControllerLayout& layout);
// Parses "4.57,3.81,..." into the free parameters in the layout's order; errors name `flag`.
std::vector<double> ParseThetaList(const std::string& text, const ControllerLayout& layout,
                                   const std::string& flag = "--theta");

// theta as a JSON object keyed by parameter name, fixed ones included.
nlohmann::json ThetaJson(const ControllerLayout& layout, std::span<const double> theta);
nlohmann::json ResultJson(const Result& r, const ControllerLayout& layout);

}  // namespace pendubench
