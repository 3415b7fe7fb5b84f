#include "experiments/io/files.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "../../core/test_cases.h"
#include "core/case.h"
#include "tests/temp_dir.h"

namespace pendubench {
namespace {

namespace fs = std::filesystem;

using testing::TempDir;

TEST(SolutionToml, IsValidTomlThatReadsBackToTheSameTheta) {
  const Case c = testing::LoadNamedCase("case_a");
  const std::vector<double> theta = {4.57, 3.81, 4.65, 3.84, 0.1, 4.16, 2.41, 0.1 + 0.2};
  TerminalReport verified;
  verified.integrator = "cvodes";
  verified.ft = 0.42389644;
  // A name with a quote, a backslash and a newline must be escaped, not break the file.
  const std::string name = "odd \"name\"\\\nline";
  const TempDir dir;
  const std::string path = dir.Write("s.toml", SolutionToml(c, name, 18446744073709551615ULL, theta, verified));
  const toml::table t = toml::parse_file(path);
  EXPECT_EQ(t["optimizer"].value<std::string>(), name);
  EXPECT_EQ(t["seed"].value<std::string>(), "18446744073709551615");
  EXPECT_EQ(t["verified"]["ft"].value<double>(), 0.42389644);
  EXPECT_EQ(t["verified"]["integrator"].value<std::string>(), "cvodes");
  ASSERT_TRUE(t["fixed"].as_array());
  EXPECT_EQ(t["fixed"][0].value<std::string>(), "phi1");
  EXPECT_EQ(t["theta"]["phi1"].value<double>(), 0.0);
  EXPECT_EQ(ReadSolutionTheta(path, c.layout), theta);  // bit for bit: shortest round-trip text
}

TEST(WriteFileAtomic, ReplacesOnlyRegularFilesAndLeavesNoTemporary) {
  const TempDir dir;
  const std::string target = dir.Write("target", "keep\n");
  fs::create_symlink(target, dir.path() / "link");
  fs::create_directories(dir.path() / "sub");
  EXPECT_THROW(WriteFileAtomic((dir.path() / "link").string(), "x"), std::runtime_error);
  EXPECT_THROW(WriteFileAtomic((dir.path() / "sub").string(), "x"), std::runtime_error);
  EXPECT_TRUE(fs::is_symlink(dir.path() / "link"));
  std::ifstream in(target);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "keep");
  WriteFileAtomic(target, "new\n");  // a regular file is replaced
  std::ifstream again(target);
  std::getline(again, line);
  EXPECT_EQ(line, "new");
  int entries = 0;  // target, link, sub: no temporary file left
  for (const auto& e : fs::directory_iterator(dir.path())) {
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
    ++entries;
  }
  EXPECT_EQ(entries, 3);
}

TEST(CheckOutputFile, RefusesWhatWouldBeReplacedWrongly) {
  const TempDir dir;
  const std::string file = dir.Write("f", "x");
  fs::create_symlink(file, dir.path() / "l");
  EXPECT_NO_THROW(CheckOutputFile(file, "--out"));
  EXPECT_NO_THROW(CheckOutputFile((dir.path() / "new/deeper/t.csv").string(), "--out"));
  for (const std::string& bad :
       {(dir.path() / "l").string(), dir.path().string(), std::string("/dev/null"), file + "/t.csv"})
    EXPECT_THROW(CheckOutputFile(bad, "--out"), std::invalid_argument) << bad;
  EXPECT_THROW(CheckOutputFolder(file, "--out"), std::invalid_argument);
  EXPECT_NO_THROW(CheckOutputFolder((dir.path() / "new").string(), "--out"));
}

// A relative name that does not exist yet ("--out out") is a new entry of the working folder.
TEST(CheckOutputFile, ARelativeNewNameIsInTheWorkingFolder) {
  const TempDir dir;
  const fs::path before = fs::current_path();
  fs::current_path(dir.path());
  EXPECT_NO_THROW(CheckOutputFolder("out", "--out"));
  EXPECT_NO_THROW(CheckOutputFolder("out/deeper", "--out"));
  EXPECT_NO_THROW(CheckOutputFile("t.csv", "--out"));
  fs::current_path(before);
}

}  // namespace
}  // namespace pendubench
