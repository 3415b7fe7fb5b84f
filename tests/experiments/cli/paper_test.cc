// `paper` refusing bad options before any work: the rows of tests/corpus/cli/paper.txt.
#include <gtest/gtest.h>

#include "cli_run.h"

namespace {

using pendubench::testing::CorpusEntry;

class PaperRefuses : public ::testing::TestWithParam<CorpusEntry> {};
TEST_P(PaperRefuses, WithExitCodeAndMessage) { pendubench::testing::ExpectRefused(GetParam()); }
INSTANTIATE_TEST_SUITE_P(Flags, PaperRefuses, ::testing::ValuesIn(pendubench::testing::CorpusRows("paper")),
                         pendubench::testing::EntryName);

}  // namespace
