// The external sort against std::stable_sort over the same rows held in memory: same bytes for
// every chunk size (one chunk, several, more than one merge pass), no chunk file left behind.
#include "experiments/suite/sorted_rows.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

namespace pendubench {
namespace {

namespace fs = std::filesystem;

class SortedRowsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("pendubench_sorted_rows_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string Write(const std::string& name, const std::string& text) const {
    const std::string path = (dir_ / name).string();
    std::ofstream(path, std::ios::binary) << text;
    return path;
  }
  static std::string Slurp(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  size_t FilesInDir() const { return static_cast<size_t>(std::distance(fs::directory_iterator(dir_), {})); }

  fs::path dir_;
};

// Rows of runs 0..runs-1 in a shuffled order, several rows per run numbered so that their order
// shows, and a row whose first field is not a number (sorted first, as RunIndexOf gives -1).
std::vector<std::string> ShuffledRows(int runs, uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<int> order;
  for (int r = 0; r < runs; ++r)
    for (int k = 0; k < 1 + static_cast<int>(rng() % 4); ++k) order.push_back(r);
  std::shuffle(order.begin(), order.end(), rng);
  std::vector<std::string> rows;
  for (size_t i = 0; i < order.size(); ++i)
    rows.push_back(std::to_string(order[i]) + ",row " + std::to_string(i) + ",0.125");
  rows.insert(rows.begin() + static_cast<long>(rows.size() / 2), "x,not a run");
  return rows;
}

std::string Reference(const std::string& header, std::vector<std::string> rows) {
  std::stable_sort(rows.begin(), rows.end(),
                   [](const std::string& a, const std::string& b) { return RunIndexOf(a) < RunIndexOf(b); });
  std::string out = header + "\n";
  for (const std::string& r : rows) out += r + "\n";
  return out;
}

std::string Lines(const std::string& header, const std::vector<std::string>& rows, size_t from, size_t to) {
  std::string out = header + "\n";
  for (size_t i = from; i < to; ++i) out += rows[i] + "\n";
  return out;
}

TEST_F(SortedRowsTest, SameBytesAsAStableSortInMemoryForEveryChunkSize) {
  const std::vector<std::string> rows = ShuffledRows(3000, 11);
  const size_t half = rows.size() / 2;
  // Two files, the first ending in a truncated row (dropped), as a killed writer leaves it.
  const std::string a = Write("a.csv", Lines("run,text,value", rows, 0, half) + "17,trunc");
  const std::string b = Write("b.csv", Lines("run,text,value", rows, half, rows.size()));
  const std::string expected = Reference("run,text,value", rows);
  // Whole input in one chunk; about 30 chunks (one merge); about 3000 chunks (several passes).
  for (const size_t chunk_bytes : {size_t{1} << 30, size_t{2000}, size_t{20}}) {
    const std::string out = (dir_ / "out.csv").string();
    WriteSortedRows({a, b}, "run,text,value", out, nullptr, chunk_bytes);
    EXPECT_EQ(Slurp(out), expected) << "chunk_bytes " << chunk_bytes;
    EXPECT_EQ(FilesInDir(), 3u) << "a chunk or temporary file was left behind";
    fs::remove(out);
  }
}

TEST_F(SortedRowsTest, SortsInPlaceAndKeepsOnlyWhatTheFilterKeeps) {
  const std::vector<std::string> rows = ShuffledRows(500, 5);
  const std::string path = Write("runs.csv", Lines("h", rows, 0, rows.size()));
  std::vector<std::string> kept;
  std::vector<std::string> seen;
  WriteSortedRows(
      {path}, "h", path,
      [&](const std::string& row, size_t input) {
        EXPECT_EQ(input, 0u);
        seen.push_back(row);
        const int run = RunIndexOf(row);
        const bool keep = run >= 0 && run % 3 == 0;
        if (keep) kept.push_back(row);
        return keep;
      },
      300);
  EXPECT_EQ(seen, rows) << "the filter sees every row once, in file order";
  EXPECT_EQ(Slurp(path), Reference("h", kept));
  EXPECT_EQ(FilesInDir(), 1u);
}

TEST_F(SortedRowsTest, CompleteLinesOnlyAndLinesLongerThanABlock) {
  const std::string long_line(200000, 'z');
  const std::string path = Write("f.csv", "h\n\n" + long_line + "\nlast without newline");
  std::vector<std::string> lines;
  ForEachCompleteLine(path, [&](const std::string& l) { lines.push_back(l); });
  EXPECT_EQ(lines, (std::vector<std::string>{"h", "", long_line}));
  EXPECT_THROW(ForEachCompleteLine((dir_ / "missing.csv").string(), [](const std::string&) {}), std::runtime_error);
}

}  // namespace
}  // namespace pendubench
