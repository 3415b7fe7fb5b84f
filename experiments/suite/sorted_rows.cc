#include "experiments/suite/sorted_rows.h"

#include <unistd.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <queue>
#include <stdexcept>
#include <utility>

namespace pendubench {
namespace {

namespace fs = std::filesystem;

constexpr size_t kMaxFanIn = 64;  // chunk files open at once in one merge pass

// Rows of one chunk: their text back to back, and where each row is.
struct Chunk {
  struct Row {
    int run;
    size_t offset, size;
  };
  std::string text;
  std::vector<Row> rows;

  void Add(const std::string& line) {
    rows.push_back({RunIndexOf(line), text.size(), line.size()});
    text += line;
  }
  void Sort() {
    std::stable_sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return a.run < b.run; });
  }
  void WriteTo(std::ofstream& out) const {
    for (const Row& r : rows) {
      out.write(text.data() + r.offset, static_cast<std::streamsize>(r.size));
      out.put('\n');
    }
  }
  void Clear() {
    text.clear();
    rows.clear();
  }
};

// A file written under a temporary name and renamed into place by Commit; removed if never committed.
class TempFile {
 public:
  explicit TempFile(std::string path) : path_(std::move(path)), out_(path_, std::ios::binary | std::ios::trunc) {
    if (!out_) throw std::runtime_error("cannot write " + path_);
  }
  ~TempFile() {
    if (!path_.empty()) {
      std::error_code ignored;
      fs::remove(path_, ignored);
    }
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  std::ofstream& out() { return out_; }
  // Closes the file and renames it to target (or keeps it under its own name when target is empty).
  void Commit(const std::string& target = "") {
    out_.close();
    if (!out_) throw std::runtime_error("cannot write " + path_ + " (disk full?)");
    if (!target.empty()) {
      std::error_code ec;
      fs::rename(path_, target, ec);
      if (ec) throw std::runtime_error("cannot write " + target + ": " + ec.message());
    }
    path_.clear();
  }

 private:
  std::string path_;
  std::ofstream out_;
};

// The chunk files of one sort, removed when it ends (in any way).
class ChunkFiles {
 public:
  explicit ChunkFiles(std::string stem) : stem_(std::move(stem)) {}
  ~ChunkFiles() {
    std::error_code ignored;
    for (const std::string& p : paths_) fs::remove(p, ignored);
  }
  ChunkFiles(const ChunkFiles&) = delete;
  ChunkFiles& operator=(const ChunkFiles&) = delete;
  std::string NewPath() {
    paths_.push_back(stem_ + std::to_string(next_++));
    return paths_.back();
  }
  void Remove(const std::string& path) {
    std::error_code ignored;
    fs::remove(path, ignored);
    paths_.erase(std::find(paths_.begin(), paths_.end(), path));
  }

 private:
  std::string stem_;
  std::vector<std::string> paths_;
  int next_ = 0;
};

// Merges sorted files into out, stably: on equal run indices the earlier file's row first.
void MergeFiles(const std::vector<std::string>& sources, std::ofstream& out) {
  std::vector<std::ifstream> in;
  std::vector<std::string> line(sources.size());
  using Head = std::pair<int, size_t>;  // (run index, source)
  std::priority_queue<Head, std::vector<Head>, std::greater<Head>> heads;
  for (size_t s = 0; s < sources.size(); ++s) {
    in.emplace_back(sources[s], std::ios::binary);
    if (!in.back()) throw std::runtime_error("cannot read " + sources[s]);
    if (std::getline(in[s], line[s])) heads.push({RunIndexOf(line[s]), s});
  }
  while (!heads.empty()) {
    const size_t s = heads.top().second;
    heads.pop();
    out << line[s] << '\n';
    if (std::getline(in[s], line[s])) heads.push({RunIndexOf(line[s]), s});
  }
  for (size_t s = 0; s < sources.size(); ++s)
    if (in[s].bad()) throw std::runtime_error("cannot read " + sources[s]);
}

}  // namespace

int RunIndexOf(const std::string& line) {
  const size_t comma = line.find(',');
  try {
    return std::stoi(line.substr(0, comma));
  } catch (const std::exception&) {
    return -1;
  }
}

void ForEachCompleteLine(const std::string& path, const std::function<void(const std::string&)>& line) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::string pending;
  std::vector<char> block(size_t{1} << 16);
  while (in) {
    in.read(block.data(), static_cast<std::streamsize>(block.size()));
    const size_t got = static_cast<size_t>(in.gcount());
    size_t pos = 0;
    while (pos < got) {
      const char* nl = static_cast<const char*>(std::memchr(block.data() + pos, '\n', got - pos));
      if (nl == nullptr) {
        pending.append(block.data() + pos, got - pos);
        break;
      }
      const size_t end = static_cast<size_t>(nl - block.data());
      pending.append(block.data() + pos, end - pos);
      line(pending);
      pending.clear();
      pos = end + 1;
    }
  }
  if (in.bad()) throw std::runtime_error("cannot read " + path);
  // What is left in pending lacks its '\n': a truncated last line, dropped.
}

void WriteSortedRows(const std::vector<std::string>& inputs, const std::string& header, const std::string& path,
                     const RowFilter& keep, size_t chunk_bytes) {
  ChunkFiles chunks(path + ".chunk." + std::to_string(::getpid()) + ".");
  std::vector<std::string> sorted;  // chunk files, in input order
  Chunk chunk;
  auto spill = [&] {
    chunk.Sort();
    const std::string p = chunks.NewPath();
    TempFile f(p);
    chunk.WriteTo(f.out());
    f.Commit();
    sorted.push_back(p);
    chunk.Clear();
  };
  for (size_t i = 0; i < inputs.size(); ++i) {
    bool first = true;
    ForEachCompleteLine(inputs[i], [&](const std::string& row) {
      if (std::exchange(first, false)) return;  // the header
      if (keep && !keep(row, i)) return;
      chunk.Add(row);
      if (chunk.text.size() >= chunk_bytes) spill();
    });
  }
  TempFile out(path + ".tmp." + std::to_string(::getpid()));
  out.out() << header << '\n';
  if (sorted.empty()) {  // everything fit in one chunk
    chunk.Sort();
    chunk.WriteTo(out.out());
  } else {
    if (!chunk.rows.empty()) spill();
    while (sorted.size() > kMaxFanIn) {  // merge consecutive groups: keeps the order of equal rows
      std::vector<std::string> next;
      for (size_t g = 0; g < sorted.size(); g += kMaxFanIn) {
        const std::vector<std::string> group(
            sorted.begin() + static_cast<long>(g),
            sorted.begin() + static_cast<long>(std::min(g + kMaxFanIn, sorted.size())));
        const std::string p = chunks.NewPath();
        TempFile merged(p);
        MergeFiles(group, merged.out());
        merged.Commit();
        next.push_back(p);
        for (const std::string& p : group) chunks.Remove(p);
      }
      sorted = std::move(next);
    }
    MergeFiles(sorted, out.out());
  }
  out.Commit(path);
}

}  // namespace pendubench
