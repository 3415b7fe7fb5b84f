// The run record's table: the two-link header is the one runs.csv has always had (byte for byte),
// chains add their columns after phiD, a run that threw gets an error row, a row identifies its run,
// and the schema lists exactly the header's columns.
#include "experiments/record/run_record.h"

#include <gtest/gtest.h>

#include "experiments/record/csv.h"
#include "tests/core/test_cases.h"

namespace pendubench {
namespace {

RunFacts FactsFor(const Case& c) {
  RunFacts f;
  f.id = {7, "s", "g", "case_a", 0, "pso", "pso", 2, 1234567890123456789ULL};
  f.problem_case = &c;
  return f;
}

TEST(RunRecord, TwoLinkHeaderIsTheLegacyOne) {
  const Case a = testing::LoadNamedCase("case_a");
  EXPECT_EQ(RunRecordColumns({&a}).HeaderLine(),
            "run,suite,group,case,instance,label,optimizer,repetition,seed,dimension,eps0,status,success,ft,"
            "verified_ft,err_q1,err_q2,dq1,dq2,tf_s,w,A1,A2,A3,A4,phi1,phi2,phi3,phi4,rollouts,derivative_rollouts,"
            "cost,peak_torque_nm,effort,backend_code,verified_ft_check,marginal,ended_at,message,fast_error,steps,"
            "refinements,polish,polish_steps,polish_cost,wall_s,cpu_s");
}

TEST(RunRecord, ChainsAddJointAndNamedParameterColumnsAfterThePhases) {
  const Case a = testing::LoadNamedCase("case_a"), four = testing::LoadNamedCase("four_link_passive_third");
  const RunRecordColumns record({&a, &four});
  const int phi4 = record.Index("phi4"), rollouts = record.Index("rollouts");
  EXPECT_EQ(record.Index("err_q3"), phi4 + 1);
  EXPECT_EQ(record.Index("err_q4"), phi4 + 2);
  EXPECT_EQ(record.Index("dq3"), phi4 + 3);
  for (const std::string& name : four.layout.free_names()) {
    const int k = record.Index(name);
    EXPECT_GE(k, 0) << name;
    if (name != "w") {
      EXPECT_GT(k, phi4) << name;
    }
    EXPECT_LT(k, rollouts) << name;
    EXPECT_EQ(record.columns()[static_cast<size_t>(k)].role, ColumnRole::kParameter) << name;
  }
}

TEST(RunRecord, AFinishedRunsRowHoldsItsPointAndAThrownOneAnErrorRow) {
  const Case a = testing::LoadNamedCase("case_a");
  const RunRecordColumns record({&a});
  RunFacts f = FactsFor(a);
  Result r;
  r.status = Status::kBudgetExhausted;
  r.message = "budget spent, best ft 0.5";
  r.theta = std::vector<double>(a.layout.num_free(), 0.25);
  r.theta[0] = 3;  // w
  r.ft = 0.5;
  r.verified.ft = 0.51;
  r.verified.err_q = {0.1, -0.2};
  r.verified.dq = {0.01, 0.02};
  r.verified.tf_s = 2.0943951023931957;
  r.rollouts = 40;
  r.cost = 40;
  r.wall_s = 0.125;
  f.result = &r;
  f.fast_error = 1e-9;
  f.cpu_s = 0.25;
  std::string line = record.Row(f);
  ASSERT_EQ(line.back(), '\n');
  line.pop_back();
  std::vector<std::string> row = SplitCsvLine(line);
  ASSERT_EQ(row.size(), record.columns().size());
  auto cell = [&](const char* name) { return row[static_cast<size_t>(record.Index(name))]; };
  EXPECT_EQ(cell("run"), "7");
  EXPECT_EQ(cell("seed"), "1234567890123456789");
  EXPECT_EQ(cell("dimension"), std::to_string(a.layout.num_free()));
  EXPECT_EQ(cell("status"), "budget_exhausted");
  EXPECT_EQ(cell("success"), "0");
  EXPECT_EQ(cell("verified_ft"), "0.51");
  EXPECT_EQ(cell("err_q2"), "-0.2");
  EXPECT_EQ(cell("w"), "3");
  EXPECT_EQ(cell("phi1"), "0");  // fixed, written too
  EXPECT_EQ(cell("A1"), "0.25");
  EXPECT_EQ(cell("message"), "budget spent, best ft 0.5");
  EXPECT_NE(line.find(",\"budget spent, best ft 0.5\","), std::string::npos) << "a comma is quoted: " << line;
  EXPECT_EQ(cell("ended_at"), "elsewhere");
  EXPECT_EQ(cell("fast_error"), "1e-09");
  EXPECT_EQ(cell("wall_s"), "0.125");
  EXPECT_EQ(cell("cpu_s"), "0.25");
  EXPECT_TRUE(record.Identifies(row, f.id));
  RunIdentity other = f.id;
  other.seed += 1;
  EXPECT_FALSE(record.Identifies(row, other));
  other = f.id;
  other.label = "pso2";
  EXPECT_FALSE(record.Identifies(row, other));

  RunFacts thrown = FactsFor(a);
  thrown.error = "bad case";
  line = record.Row(thrown);
  line.pop_back();
  row = SplitCsvLine(line);
  EXPECT_EQ(cell("status"), "backend_error");
  EXPECT_EQ(cell("success"), "0");
  EXPECT_EQ(cell("marginal"), "0");
  EXPECT_EQ(cell("ended_at"), "error");
  EXPECT_EQ(cell("message"), "exception: bad case");
  EXPECT_EQ(cell("ft"), "");
  EXPECT_EQ(cell("rollouts"), "");
  EXPECT_EQ(cell("w"), "");
  EXPECT_EQ(cell("wall_s"), "0");
}

TEST(RunRecord, SchemaListsTheHeadersColumnsWithTypes) {
  const Case a = testing::LoadNamedCase("case_a");
  const RunRecordColumns record({&a});
  const nlohmann::json schema = record.Schema();
  ASSERT_EQ(schema.size(), record.columns().size());
  for (size_t k = 0; k < schema.size(); ++k) EXPECT_EQ(schema[k]["name"], record.Names()[k]);
  EXPECT_EQ(schema[record.Index("seed")]["type"], "seed");
  EXPECT_EQ(schema[record.Index("success")]["type"], "flag");
  EXPECT_EQ(schema[record.Index("rollouts")]["type"], "count");
  EXPECT_EQ(schema[record.Index("tf_s")]["unit"], "s");
  EXPECT_EQ(schema[record.Index("wall_s")]["role"], "timing");
  EXPECT_EQ(schema[record.Index("cpu_s")]["role"], "timing");
  // Timing last: a comparison of two sweeps drops the last two cells.
  EXPECT_EQ(record.Names().back(), "cpu_s");
  EXPECT_EQ(record.Names()[record.Names().size() - 2], "wall_s");
}

}  // namespace
}  // namespace pendubench
