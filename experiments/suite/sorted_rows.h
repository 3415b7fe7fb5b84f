// Putting a suite's CSV files (runs.csv, trace.csv) into run-list order without reading them into
// memory whole: an external merge sort of their rows by run index. Memory stays at about one chunk
// of rows however many runs the files hold, so a sweep's peak does not grow with its length.
#pragma once

#include <cstddef>
#include <functional>
#include <string>
#include <vector>

namespace pendubench {

// The run index a row starts with (its first field); -1 when that is not a number.
int RunIndexOf(const std::string& line);

// Calls line(text) for every complete line of path (one ending in '\n'; text without it), the
// header included, reading a block at a time. A truncated last line (a killed writer's) is
// skipped. Throws std::runtime_error if path cannot be read.
void ForEachCompleteLine(const std::string& path, const std::function<void(const std::string&)>& line);

// Whether to keep a row: the row and the index of its file in `inputs`. Called once per row, in
// file order, so it may keep state (e.g. drop a run's second row).
using RowFilter = std::function<bool(const std::string& row, size_t input)>;

inline constexpr size_t kSortChunkBytes = size_t{1} << 18;

// Writes `header` and then the kept rows of `inputs` (each file's first line, its header, skipped),
// stably sorted by RunIndexOf: the bytes of std::stable_sort over the files' rows concatenated in
// order, so rows of one run keep their order and an earlier file's come first. Holds about
// chunk_bytes of row text at a time: longer inputs go through sorted chunk files next to `path`,
// merged (at most 64 at once) and removed. Writes `path` by renaming a temporary file into place,
// so `path` may be one of the inputs. Throws std::runtime_error naming the file that failed.
void WriteSortedRows(const std::vector<std::string>& inputs, const std::string& header, const std::string& path,
                     const RowFilter& keep = nullptr, size_t chunk_bytes = kSortChunkBytes);

}  // namespace pendubench
