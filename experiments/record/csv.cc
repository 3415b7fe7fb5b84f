#include "experiments/record/csv.h"

#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace pendubench {

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos && !s.empty() && s.front() != ' ') return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::vector<std::string> SplitCsvLine(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  bool quoted = false;
  for (size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"')
        cur += '"', ++i;
      else if (c == '"')
        quoted = false;
      else
        cur += c;
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

double ParseCsvNumber(const std::string& cell, double missing) {
  if (cell.empty()) return missing;
  if (cell == "inf") return std::numeric_limits<double>::infinity();
  try {
    return std::stod(cell);
  } catch (const std::exception&) {
    return missing;
  }
}

int CsvTable::Column(const std::string& name) const {
  for (size_t i = 0; i < header.size(); ++i)
    if (header[i] == name) return static_cast<int>(i);
  return -1;
}

CsvTable ReadCsv(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::stringstream whole;
  whole << in.rdbuf();
  const std::string text = whole.str();
  CsvTable t;
  size_t pos = 0, number = 0;
  for (size_t nl; (nl = text.find('\n', pos)) != std::string::npos; pos = nl + 1) {  // complete lines only
    const std::string line = text.substr(pos, nl - pos);
    if (++number == 1) {
      t.header = SplitCsvLine(line);
      continue;
    }
    if (line.empty()) continue;
    auto row = SplitCsvLine(line);
    if (row.size() != t.header.size())
      throw std::runtime_error(path + ":" + std::to_string(number) + ": " + std::to_string(row.size()) +
                               " fields, the header has " + std::to_string(t.header.size()));
    t.rows.push_back(std::move(row));
  }
  if (number == 0) throw std::runtime_error(path + ": empty file (no header)");
  return t;
}

}  // namespace pendubench
