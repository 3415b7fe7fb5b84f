// The CSV codec of every file pendubench writes and reads back (runs.csv, trace.csv, the report's
// tables): RFC 4180 quoting, one record per line, a header first.
#pragma once

#include <string>
#include <vector>

namespace pendubench {

std::string CsvField(const std::string& s);                      // quotes when needed
std::vector<std::string> SplitCsvLine(const std::string& line);  // one line, RFC 4180 quoting

// A numeric cell: the number, "inf" as infinity, `missing` for an empty or unreadable cell.
double ParseCsvNumber(const std::string& cell, double missing);

struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int Column(const std::string& name) const;  // -1 if absent
};
// The complete lines of path (a truncated last line is dropped), split; throws std::runtime_error
// naming the file (and the line whose field count differs from the header's).
CsvTable ReadCsv(const std::string& path);

}  // namespace pendubench
