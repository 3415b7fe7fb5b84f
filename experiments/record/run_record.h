// The run record: what one run of a suite leaves in runs.csv and trace.csv. One table of columns
// (name, type, unit, meaning, role, getter) makes the header, every row, the check that a row is a
// given run (resume without a manifest), the parameter columns the export reads and the schema
// manifest.json carries ("runs_csv"), from which the Python loaders take their dtypes.
//
// runs.csv holds one row per finished run, its cells empty where a value does not exist (a run that
// threw has no point; a two-link run has no err_q3). RunRecordColumns lists the columns with their
// meanings; `pendubench formats [SUITE]` prints them as the table docs/file-formats.md holds.
//
// Timing columns (wall_s, cpu_s) come last, so that a comparison of two sweeps drops them; every
// other cell is a function of the suite file, the case files and the build.
#pragma once

#include <cstdint>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "core/case.h"
#include "core/objective.h"
#include "optimizers/optimizer.h"

namespace pendubench {

// Which run of which suite: the identity columns of its row.
struct RunIdentity {
  int index = 0;  // in the suite's run list
  std::string suite, group, family;
  int instance = 0;  // 0: a listed case; k: the generator's k-th instance
  std::string label, optimizer;
  int repetition = 0;
  uint64_t seed = 0;
};

// What a finished run produced: everything its row is made of.
struct RunFacts {
  RunIdentity id;
  const Case* problem_case = nullptr;  // the instance's case
  const Result* result = nullptr;      // null: the run threw before it finished (error says why)
  std::string error;                   // the exception's text when it did
  double fast_error = std::numeric_limits<double>::quiet_NaN();  // SteeringProblem::FastError at the best point
  double cpu_s = 0;                                              // the worker thread's CPU time for the run
  int steps = 0;        // the fast integrator's steps the run ended at (0: the run threw before it had one)
  int refinements = 0;  // the doublings of those steps during the run (Objective::refinements)
};

enum class ColumnType {
  kInteger,  // never empty
  kSeed,     // unsigned 64-bit
  kCount,    // an integer, empty in the row of a run that threw
  kReal,     // round-trip decimal (core/format.h), empty where no value exists
  kFlag,     // 0 or 1
  kText,
};
enum class ColumnRole {
  kIdentity,   // which run: the suite, the instance, the variant, the repetition and seed
  kOutcome,    // how it ended: status, verified figures, counts, the terminal state
  kParameter,  // the best point's harmonic parameters, fixed ones too (by name)
  kTiming,     // wall and CPU seconds: the only cells that differ between two sweeps of one suite
};
const char* ToString(ColumnType t);  // "integer", "seed", "count", "real", "flag", "text"
const char* ToString(ColumnRole r);  // "identity", "outcome", "parameter", "timing"

struct RunColumn {
  std::string name;
  ColumnType type;
  std::string unit;  // "" for a pure number or text
  std::string meaning;
  ColumnRole role;
  std::function<std::string(const RunFacts&)> get;  // the cell's text (unquoted)
};

// The columns of one suite's runs.csv. The harmonic columns (A1..AD, phi1..phiD) go up to the largest
// D among the cases; a suite with n-link chains adds err_qJ and dqJ for joints 3..n of the widest
// chain and one named column per parameter of the cases with a series per active joint (A1_1,
// phi3_2, ...; their A1.. and phi1.. cells stay empty). A two-link suite's file is the same as
// before the chains existed.
class RunRecordColumns {
 public:
  explicit RunRecordColumns(const std::vector<const Case*>& cases);

  const std::vector<RunColumn>& columns() const { return columns_; }
  std::vector<std::string> Names() const;
  std::string HeaderLine() const;              // without the '\n'
  std::string Row(const RunFacts& run) const;  // one CSV line with its '\n'
  int Index(std::string_view name) const;      // -1 if absent
  // Whether a parsed row is the run `id`: every identity column agrees.
  bool Identifies(const std::vector<std::string>& row, const RunIdentity& id) const;
  // [{name, type, unit, meaning, role}] for manifest.json.
  nlohmann::json Schema() const;

 private:
  std::vector<RunColumn> columns_;
};

// trace.csv: the Objective's anytime trace of each run (improvements of at least 10% and the final
// point). Columns run, rollouts, derivative_rollouts, cost, ft, wall_s.
extern const char* const kTraceCsvHeader;
std::string TraceRows(int run, const std::vector<TracePoint>& trace);

// A runs.csv row as the report reads it; columns older files lack keep these defaults.
struct RecordedRun {
  int run = 0;
  std::string group, case_name, label, optimizer, status;
  int instance = 0, repetition = 0, dimension = 0;
  bool success = false, marginal = false;
  double verified_ft = std::numeric_limits<double>::infinity();  // inf where the run has no point
  double verified_ft_check = std::numeric_limits<double>::quiet_NaN();
  double tf_s = std::numeric_limits<double>::quiet_NaN(), peak_nm = std::numeric_limits<double>::quiet_NaN();
  double cost = 0, wall_s = 0, eps0 = 0;
  std::string ended_at;
  double fast_error = std::numeric_limits<double>::quiet_NaN();
  bool error() const { return status == "backend_error" || status == "numerical_failure"; }
  std::string problem() const { return case_name + "#" + std::to_string(instance); }
};
// Reads runs.csv; throws std::invalid_argument naming the file and a missing required column.
std::vector<RecordedRun> ReadRunRecords(const std::string& path);
// Whether the file has the reference's second figure (verified_ft_check): files older than it hold
// one figure, so no run in them is marginal.
bool HasCheckFigure(const std::string& path);

}  // namespace pendubench
