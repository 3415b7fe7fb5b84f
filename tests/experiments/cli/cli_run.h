// Running the pendubench binary as a user would, and the malformed-input corpus (tests/corpus/):
// every entry names an input, the exit code it must give and a fragment of its one-line message.
#pragma once

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

namespace pendubench::testing {

struct CliRun {
  int exit_code = -1;
  std::string out, err;
};

// Runs `pendubench ARGS` through the shell (so ARGS may redirect), capturing stdout and stderr.
inline CliRun Pendubench(const std::string& args) {
  const std::filesystem::path err_file =
      std::filesystem::temp_directory_path() / ("pendubench_err_" + std::to_string(::getpid()));
  const std::string cmd = std::string(PENDUBENCH_BINARY) + " " + args + " 2>" + err_file.string();
  CliRun r;
  FILE* p = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf{};
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.out.append(buf.data(), n);
  const int status = pclose(p);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream e(err_file);
  r.err.assign(std::istreambuf_iterator<char>(e), {});
  std::filesystem::remove(err_file);
  return r;
}

inline std::string CorpusDir() { return std::string(PENDUBENCH_SOURCE_DIR) + "/tests/corpus"; }

// One malformed input: what to run and what must come back.
struct CorpusEntry {
  std::string name;  // test name: the file's stem or the row's label
  std::string args;  // pendubench arguments, with {src}, {corpus} and {tmp} placeholders
  int exit_code = 2;
  std::string fragment;  // must appear in the one line on stderr
};

// gtest prints a parameter by its name, not its bytes.
inline void PrintTo(const CorpusEntry& e, std::ostream* os) { *os << e.name; }

inline std::string Trim(std::string s) {
  s.erase(0, s.find_first_not_of(" \t"));
  s.erase(s.find_last_not_of(" \t\r") + 1);
  return s;
}

// "EXIT | FRAGMENT" (a file's "# expect: ..." line) or "LABEL | EXIT | FRAGMENT | ARGS" (a row).
inline std::vector<std::string> SplitBars(const std::string& line, size_t parts) {
  std::vector<std::string> out;
  size_t from = 0;
  for (size_t k = 0; k + 1 < parts; ++k) {
    const size_t bar = line.find(" | ", from);
    if (bar == std::string::npos) return {};
    out.push_back(Trim(line.substr(from, bar - from)));
    from = bar + 3;
  }
  out.push_back(Trim(line.substr(from)));
  return out;
}

// Files of tests/corpus/KIND/ (KIND = case, suite, solution); the first line of each is
// "# expect: EXIT | FRAGMENT"; `command` runs one ({file} is its path).
inline std::vector<CorpusEntry> CorpusFiles(const std::string& kind, const std::string& command) {
  std::vector<CorpusEntry> entries;
  for (const auto& f : std::filesystem::directory_iterator(CorpusDir() + "/" + kind)) {
    std::ifstream in(f.path());
    std::string first;
    std::getline(in, first);
    const std::string tag = "# expect: ";
    const auto parts = first.rfind(tag, 0) == 0 ? SplitBars(first.substr(tag.size()), 2) : std::vector<std::string>{};
    CorpusEntry e;
    e.name = kind + "_" + f.path().stem().string();
    std::replace(e.name.begin(), e.name.end(), '-', '_');
    if (parts.size() != 2) {
      e.exit_code = -2;  // reported by the test as a malformed corpus file
      e.fragment = f.path().string() + ": the first line must be \"# expect: EXIT | FRAGMENT\"";
    } else {
      e.exit_code = std::stoi(parts[0]);
      e.fragment = parts[1];
    }
    std::string args = command;
    args.replace(args.find("{file}"), 6, f.path().string());
    e.args = args;
    entries.push_back(e);
  }
  std::sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) { return a.name < b.name; });
  return entries;
}

// Rows of tests/corpus/cli/COMMAND.txt: "LABEL | EXIT | FRAGMENT | ARGS"; '#' starts a comment line.
inline std::vector<CorpusEntry> CorpusRows(const std::string& command) {
  std::vector<CorpusEntry> entries;
  std::ifstream in(CorpusDir() + "/cli/" + command + ".txt");
  std::string line;
  while (std::getline(in, line)) {
    if (Trim(line).empty() || Trim(line)[0] == '#') continue;
    const auto parts = SplitBars(line, 4);
    CorpusEntry e;
    if (parts.size() != 4) {
      e.name = "malformed_row_" + std::to_string(entries.size());
      e.exit_code = -2;
      e.fragment = "row \"" + line + "\" must be LABEL | EXIT | FRAGMENT | ARGS";
    } else {
      e = {command + "_" + parts[0], parts[3], std::stoi(parts[1]), parts[2]};
    }
    entries.push_back(e);
  }
  return entries;
}

inline std::string Substitute(std::string s, const std::string& key, const std::string& value) {
  for (size_t at = s.find(key); at != std::string::npos; at = s.find(key, at + value.size()))
    s.replace(at, key.size(), value);
  return s;
}

// Runs one entry in a fresh folder {tmp} holding a regular file `file`, a folder `dir` and a symlink
// `link` to `file`, and checks: the exit code, one line on stderr with the fragment, nothing
// written to {tmp} (no output, no temporary file) and the fixtures untouched.
inline void ExpectRefused(const CorpusEntry& e) {
  ASSERT_NE(e.exit_code, -2) << e.fragment;
  namespace fs = std::filesystem;
  const fs::path tmp = fs::temp_directory_path() / ("pendubench_corpus_" + std::to_string(::getpid()) + "_" + e.name);
  fs::remove_all(tmp);
  fs::create_directories(tmp / "dir");
  std::ofstream(tmp / "file") << "keep\n";
  fs::create_symlink(tmp / "file", tmp / "link");
  auto expand = [&](std::string s) {
    s = Substitute(s, "{tmp}", tmp.string());
    s = Substitute(s, "{src}", PENDUBENCH_SOURCE_DIR);
    return Substitute(s, "{corpus}", CorpusDir());
  };
  const std::string args = expand(e.args), fragment = expand(e.fragment);
  const CliRun r = Pendubench(args);
  EXPECT_EQ(r.exit_code, e.exit_code) << args << "\n" << r.err;
  EXPECT_NE(r.err.find(fragment), std::string::npos) << args << "\nstderr: " << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << args << "\n" << r.err;
  EXPECT_EQ(r.out, "") << args;  // refused before any work: no report
  std::set<std::string> left;
  for (const auto& f : fs::recursive_directory_iterator(tmp)) left.insert(f.path().lexically_relative(tmp).string());
  EXPECT_EQ(left, (std::set<std::string>{"dir", "file", "link"})) << args;
  EXPECT_TRUE(fs::is_symlink(tmp / "link")) << args;
  std::ifstream kept(tmp / "file");
  std::string content;
  std::getline(kept, content);
  EXPECT_EQ(content, "keep") << args;
  fs::remove_all(tmp);
}

inline std::string EntryName(const ::testing::TestParamInfo<CorpusEntry>& info) {
  std::string n = info.param.name;
  for (char& c : n)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return n;
}

}  // namespace pendubench::testing
