#include "config/csv.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <set>

namespace cobot_guard {

namespace {

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos)
    return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    out.push_back(
        trim(line.substr(start, comma == std::string::npos ? std::string::npos : comma - start)));
    if (comma == std::string::npos)
      break;
    start = comma + 1;
  }
  return out;
}

}  // namespace

CsvTable CsvTable::read(const std::filesystem::path& path) {
  CsvTable t;
  t.file_ = path.string();
  std::ifstream in(path);
  if (!in)
    throw ConfigError(t.file_ + ": cannot open file");
  std::string line;
  int number = 0;
  while (std::getline(in, line)) {
    ++number;
    const std::string s = trim(line);
    if (s.empty() || s[0] == '#')
      continue;
    const std::vector<std::string> cells = split(s);
    if (t.header_.empty()) {
      std::set<std::string> seen;
      for (const std::string& c : cells) {
        if (c.empty())
          throw ConfigError(t.file_ + ":" + std::to_string(number) + ": empty column name");
        if (!seen.insert(c).second) {
          throw ConfigError(t.file_ + ":" + std::to_string(number) + ": column '" + c +
                            "' appears twice");
        }
      }
      t.header_ = cells;
      t.header_line_ = number;
      continue;
    }
    if (cells.size() != t.header_.size()) {
      throw ConfigError(t.file_ + ":" + std::to_string(number) + ": " +
                        std::to_string(cells.size()) + " values, the header has " +
                        std::to_string(t.header_.size()));
    }
    std::vector<double> row(cells.size());
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const std::string& cell = cells[c];
      double v = 0.0;
      const auto [end, ec] = std::from_chars(cell.data(), cell.data() + cell.size(), v);
      if (cell.empty() || ec != std::errc() || end != cell.data() + cell.size() ||
          !std::isfinite(v)) {
        throw ConfigError(t.file_ + ":" + std::to_string(number) + ": column '" + t.header_[c] +
                          "': '" + cell + "' is not a finite number");
      }
      row[c] = v;
    }
    t.values_.push_back(std::move(row));
    t.lines_.push_back(number);
  }
  if (t.header_.empty())
    throw ConfigError(t.file_ + ":1: empty file: expected a header line");
  return t;
}

bool CsvTable::has(const std::string& name) const {
  for (const std::string& h : header_) {
    if (h == name)
      return true;
  }
  return false;
}

std::size_t CsvTable::column(const std::string& name) const {
  for (std::size_t i = 0; i < header_.size(); ++i) {
    if (header_[i] == name)
      return i;
  }
  std::string all;
  for (const std::string& h : header_)
    all += (all.empty() ? "" : ", ") + h;
  throw ConfigError(file_ + ":" + std::to_string(header_line_) + ": missing column '" + name +
                    "' (columns: " + all + ")");
}

}  // namespace cobot_guard
