#include "config/yaml_reader.hpp"

#include <cmath>
#include <sstream>

namespace cobot_guard::yaml {

namespace {

std::string show(const YAML::Node& n) {
  if (!n.IsDefined() || n.IsNull())
    return "(empty)";
  if (n.IsScalar())
    return "'" + n.Scalar() + "'";
  std::ostringstream s;
  s << (n.IsSequence() ? "a list" : "a mapping");
  return s.str();
}

std::string format_number(double v) {
  std::ostringstream s;
  s << v;
  return s.str();
}

}  // namespace

bool Range::contains(double v) const {
  if (!std::isfinite(v))
    return false;
  const bool above = min_open ? v > min : v >= min;
  const bool below = max_open ? v < max : v <= max;
  return above && below;
}

std::string Range::describe() const {
  const bool has_min = std::isfinite(min);
  const bool has_max = std::isfinite(max);
  if (has_min && has_max) {
    return std::string("must be in ") + (min_open ? "(" : "[") + format_number(min) + ", " +
           format_number(max) + (max_open ? ")" : "]");
  }
  if (has_min)
    return std::string("must be ") + (min_open ? "> " : ">= ") + format_number(min);
  if (has_max)
    return std::string("must be ") + (max_open ? "< " : "<= ") + format_number(max);
  return "must be a finite number";
}

int line_of(const YAML::Node& node) {
  if (!node.IsDefined())
    return 0;
  const int line = node.Mark().line;
  return line >= 0 ? line + 1 : 0;
}

YAML::Node load_file(const std::string& file) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::BadFile&) {
    throw ConfigError(file + ": cannot open file");
  } catch (const YAML::ParserException& e) {
    throw ConfigError(file + ":" + std::to_string(e.mark.line + 1) + ": not valid YAML: " + e.msg);
  }
  if (!root.IsMap())
    throw ConfigError(file + ":1: top level must be a mapping of keys");
  return root;
}

Map::Map(const YAML::Node& node, std::string path, const std::string& file)
    : node_(node), path_(std::move(path)), file_(&file) {
  if (!node_.IsMap()) {
    throw ConfigError(file + ":" + std::to_string(line_of(node_)) + ": " +
                      (path_.empty() ? "top level" : path_) + ": " + show(node_) +
                      ": expected a mapping of keys");
  }
}

std::string Map::key_path(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

void Map::fail(const std::string& key, const std::string& what) const {
  const YAML::Node value = node_[key];
  const int line = value.IsDefined() ? line_of(value) : line_of(node_);
  throw ConfigError(*file_ + ":" + std::to_string(line) + ": " + key_path(key) + ": " +
                    (value.IsDefined() ? show(value) + ": " : "") + what);
}

void Map::fail_here(const std::string& what) const {
  throw ConfigError(*file_ + ":" + std::to_string(line_of(node_)) + ": " +
                    (path_.empty() ? "top level" : path_) + ": " + what);
}

bool Map::has(const std::string& key) const {
  return node_[key].IsDefined();
}

YAML::Node Map::required(const std::string& key) {
  read_.insert(key);
  const YAML::Node value = node_[key];
  if (!value.IsDefined() || value.IsNull())
    fail(key, "required key is missing");
  return value;
}

YAML::Node Map::raw(const std::string& key) {
  return required(key);
}

double Map::to_number(const YAML::Node& n, const std::string& key) const {
  if (!n.IsScalar())
    fail(key, "expected a number");
  double v = 0.0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    fail(key, "expected a number");
  }
  return v;
}

double Map::number(const std::string& key, Range range) {
  const double v = to_number(required(key), key);
  if (!range.contains(v))
    fail(key, range.describe());
  return v;
}

std::optional<double> Map::optional_number(const std::string& key, Range range) {
  if (!has(key)) {
    read_.insert(key);
    return std::nullopt;
  }
  return number(key, range);
}

int Map::integer(const std::string& key, int min, int max) {
  const YAML::Node n = required(key);
  int v = 0;
  try {
    v = n.as<int>();
  } catch (const YAML::Exception&) {
    fail(key, "expected an integer");
  }
  if (v < min || v > max) {
    fail(key, "must be an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]");
  }
  return v;
}

std::string Map::string(const std::string& key) {
  const YAML::Node n = required(key);
  if (!n.IsScalar() || n.Scalar().empty())
    fail(key, "expected a non-empty string");
  return n.Scalar();
}

std::optional<std::string> Map::optional_string(const std::string& key) {
  if (!has(key)) {
    read_.insert(key);
    return std::nullopt;
  }
  return string(key);
}

bool Map::boolean(const std::string& key) {
  const YAML::Node n = required(key);
  bool v = false;
  try {
    v = n.as<bool>();
  } catch (const YAML::Exception&) {
    fail(key, "expected true or false");
  }
  return v;
}

std::size_t Map::choice(const std::string& key, std::initializer_list<const char*> options) {
  const std::string value = string(key);
  std::size_t i = 0;
  std::string expected;
  for (const char* o : options) {
    if (value == o)
      return i;
    expected += (i == 0 ? "" : i + 1 == options.size() ? " or " : ", ") + std::string(o);
    ++i;
  }
  fail(key, "expected " + expected);
}

std::vector<double> Map::numbers(const std::string& key, int size, Range range) {
  const YAML::Node n = required(key);
  if (!n.IsSequence() || n.size() == 0 ||
      (size >= 0 && n.size() != static_cast<std::size_t>(size))) {
    fail(key, size >= 0 ? "expected a list of " + std::to_string(size) + " numbers"
                        : "expected a non-empty list of numbers");
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    const std::string item_key = key + "[" + std::to_string(i) + "]";
    double v = 0.0;
    try {
      if (!n[i].IsScalar())
        throw YAML::Exception(YAML::Mark::null_mark(), "");
      v = n[i].as<double>();
    } catch (const YAML::Exception&) {
      throw ConfigError(*file_ + ":" + std::to_string(line_of(n[i])) + ": " + key_path(item_key) +
                        ": " + show(n[i]) + ": expected a number");
    }
    if (!range.contains(v)) {
      throw ConfigError(*file_ + ":" + std::to_string(line_of(n[i])) + ": " + key_path(item_key) +
                        ": " + show(n[i]) + ": " + range.describe());
    }
    out.push_back(v);
  }
  return out;
}

Map Map::map(const std::string& key) {
  return Map(required(key), key_path(key), *file_);
}

std::vector<Map> Map::list(const std::string& key) {
  const YAML::Node n = required(key);
  if (!n.IsSequence())
    fail(key, "expected a list");
  std::vector<Map> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    out.emplace_back(n[i], key_path(key) + "[" + std::to_string(i) + "]", *file_);
  }
  return out;
}

void Map::finish() const {
  for (const auto& kv : node_) {
    const std::string key = kv.first.Scalar();
    if (read_.count(key) == 0) {
      throw ConfigError(*file_ + ":" + std::to_string(line_of(kv.first)) + ": " + key_path(key) +
                        ": unknown key (see docs/formats.md)");
    }
  }
}

}  // namespace cobot_guard::yaml
