// `run`, `report` and `merge` refusing bad input before any run: the rows of
// tests/corpus/cli/run.txt and every malformed suite file of the corpus.
#include <gtest/gtest.h>

#include "cli_run.h"

namespace {

using pendubench::testing::CorpusEntry;

class RunRefuses : public ::testing::TestWithParam<CorpusEntry> {};
TEST_P(RunRefuses, WithExitCodeAndMessage) { pendubench::testing::ExpectRefused(GetParam()); }
INSTANTIATE_TEST_SUITE_P(Flags, RunRefuses, ::testing::ValuesIn(pendubench::testing::CorpusRows("run")),
                         pendubench::testing::EntryName);
INSTANTIATE_TEST_SUITE_P(SuiteFiles, RunRefuses,
                         ::testing::ValuesIn(pendubench::testing::CorpusFiles("suite",
                                                                              "run {file} --quiet --out {tmp}/out")),
                         pendubench::testing::EntryName);

}  // namespace
