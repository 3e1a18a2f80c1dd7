#pragma once
/// A checked view of one YAML mapping: every read names file, line and dotted key on failure,
/// and finish() rejects keys nobody read (typos must not become silent defaults).

#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "config/config_error.hpp"

namespace cobot_guard::yaml {

/// Accepted interval of a number.
struct Range {
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false;
  bool max_open = false;

  static Range any() { return {}; }
  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, false}; }
  static Range non_negative() { return {0.0, std::numeric_limits<double>::infinity()}; }
  static Range closed(double lo, double hi) { return {lo, hi}; }
  [[nodiscard]] bool contains(double v) const;
  [[nodiscard]] std::string describe() const;
};

class Map {
 public:
  /// `path` is the dotted key of this mapping ("" at the top); throws unless node is a map.
  Map(const YAML::Node& node, std::string path, const std::string& file);

  [[nodiscard]] bool has(const std::string& key) const;
  [[nodiscard]] double number(const std::string& key, Range range);
  [[nodiscard]] std::optional<double> optional_number(const std::string& key, Range range);
  [[nodiscard]] int integer(const std::string& key, int min, int max);
  [[nodiscard]] std::string string(const std::string& key);
  [[nodiscard]] std::optional<std::string> optional_string(const std::string& key);
  [[nodiscard]] bool boolean(const std::string& key);
  /// One of the listed words; returns its index. Otherwise fails with "expected a, b or c".
  [[nodiscard]] std::size_t choice(const std::string& key,
                                   std::initializer_list<const char*> options);
  /// A list of numbers; `size` < 0 accepts any non-empty length.
  [[nodiscard]] std::vector<double> numbers(const std::string& key, int size, Range range);
  [[nodiscard]] Map map(const std::string& key);
  [[nodiscard]] std::vector<Map> list(const std::string& key);
  /// The raw node (after marking the key read), for values of more than one shape.
  [[nodiscard]] YAML::Node raw(const std::string& key);

  /// Throws naming the first key that was never read.
  void finish() const;

  /// Throws ConfigError "file:line: path.key: value: what" at the key's value.
  [[noreturn]] void fail(const std::string& key, const std::string& what) const;
  [[noreturn]] void fail_here(const std::string& what) const;

  [[nodiscard]] const std::string& path() const { return path_; }
  [[nodiscard]] const std::string& file() const { return *file_; }
  [[nodiscard]] std::string key_path(const std::string& key) const;

 private:
  [[nodiscard]] YAML::Node required(const std::string& key);
  [[nodiscard]] double to_number(const YAML::Node& n, const std::string& key) const;

  YAML::Node node_;
  std::string path_;
  const std::string* file_;
  std::set<std::string> read_;
};

/// Loads a YAML file whose top level is a mapping; throws ConfigError naming file and line.
[[nodiscard]] YAML::Node load_file(const std::string& file);

/// 1-based line of a node, 0 when unknown.
[[nodiscard]] int line_of(const YAML::Node& node);

}  // namespace cobot_guard::yaml
