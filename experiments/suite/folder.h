// A run folder's files: whole-row appends that a kill cannot interleave, the folder's lock, and the
// small file helpers the runner and merge share.
#pragma once

#include <filesystem>
#include <string>

namespace pendubench {

std::string ReadFile(const std::string& path);  // the bytes; throws std::runtime_error naming the file
std::string Now();                              // UTC, ISO 8601 ("2026-12-19T23:06:20Z")
// The first complete line of a file (its header), empty if it has none; throws if it cannot be read.
std::string FirstLine(const std::string& path);

// Appends whole rows with one write() each, so a kill leaves at most one truncated last line.
class AppendFile {
 public:
  explicit AppendFile(const std::string& path);
  ~AppendFile();
  AppendFile(const AppendFile&) = delete;
  AppendFile& operator=(const AppendFile&) = delete;
  void Write(const std::string& s);

 private:
  std::string path_;
  int fd_ = -1;
};

// The run folder's lock: an flock on OUT/run.lock, held for the whole sweep. The kernel drops it
// when the holder exits in any way (kill -9 included), so a lock file left behind is stale by
// definition and the next run takes it over; a live holder makes a second run or --resume refuse
// (std::invalid_argument naming the holder).
class FolderLock {
 public:
  explicit FolderLock(const std::filesystem::path& dir);
  ~FolderLock();  // closing releases the flock
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace pendubench
