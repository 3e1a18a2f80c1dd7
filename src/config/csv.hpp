#pragma once
/// Numeric CSV files (docs/formats.md): a header line of column names, then rows of finite
/// numbers. Lines starting with '#' and blank lines are skipped. Errors throw ConfigError with
/// file, line, column and value.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "config/config_error.hpp"

namespace cobot_guard {

class CsvTable {
 public:
  /// Reads and checks the whole file.
  static CsvTable read(const std::filesystem::path& file);

  [[nodiscard]] std::size_t rows() const { return values_.size(); }
  [[nodiscard]] bool has(const std::string& column) const;
  /// Index of a required column; throws ConfigError naming the file and the column.
  [[nodiscard]] std::size_t column(const std::string& name) const;
  [[nodiscard]] double at(std::size_t row, std::size_t column) const {
    return values_[row][column];
  }
  [[nodiscard]] const std::string& file() const { return file_; }
  [[nodiscard]] int line_of(std::size_t row) const { return lines_[row]; }

 private:
  std::string file_;
  int header_line_ = 1;
  std::vector<std::string> header_;
  std::vector<std::vector<double>> values_;
  std::vector<int> lines_;
};

}  // namespace cobot_guard
