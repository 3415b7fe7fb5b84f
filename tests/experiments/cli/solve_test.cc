// `solve` refusing bad input before any search: the rows of tests/corpus/cli/solve.txt.
#include <gtest/gtest.h>

#include "cli_run.h"

namespace {

using pendubench::testing::CorpusEntry;

class SolveRefuses : public ::testing::TestWithParam<CorpusEntry> {};
TEST_P(SolveRefuses, WithExitCodeAndMessage) { pendubench::testing::ExpectRefused(GetParam()); }
INSTANTIATE_TEST_SUITE_P(Flags, SolveRefuses, ::testing::ValuesIn(pendubench::testing::CorpusRows("solve")),
                         pendubench::testing::EntryName);

}  // namespace
