#include "toml_reader.hpp"

#include <charconv>
#include <cmath>
#include <system_error>

#include "spoofguard/common/number_text.hpp"

namespace spoofguard::models::detail {

namespace {

std::string join(std::initializer_list<std::string_view> names) {
  std::string out;
  for (auto name : names) {
    if (!out.empty()) out += ", ";
    out += name;
  }
  return out;
}

bool contains(std::initializer_list<std::string_view> names, std::string_view name) {
  for (auto candidate : names) {
    if (candidate == name) return true;
  }
  return false;
}

}  // namespace

toml::table parse_toml(std::string_view text, const std::string& label) {
  try {
    return toml::parse(text, std::string_view(label));
  } catch (const toml::parse_error& err) {
    const auto& begin = err.source().begin;
    std::string description(err.description());
    for (char& c : description) {
      if (c == '\n' || c == '\r') c = ' ';
    }
    throw common::InputError(label,
                     "line " + std::to_string(begin.line) + ", column " +
                         std::to_string(begin.column),
                     "expected valid TOML, got a syntax error: " + description);
  }
}

std::string type_name(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::table: return "a table";
    case toml::node_type::array: return "an array";
    case toml::node_type::string: return "a string \"" + std::string(*node.value<std::string>()) + "\"";
    case toml::node_type::integer: return "an integer";
    case toml::node_type::floating_point: return "a float";
    case toml::node_type::boolean: return "a boolean";
    case toml::node_type::date: return "a date";
    case toml::node_type::time: return "a time";
    case toml::node_type::date_time: return "a date-time";
    case toml::node_type::none: break;
  }
  return "nothing";
}

std::string format_number(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  // The fewest significant digits that read back to `value` (nicer to read than 17). A trial that
  // reads back out of range or subnormal ends the search at 17 digits, as std::stod's out_of_range
  // did when this was written with streams: the messages keep their bytes.
  for (int digits = 1; digits < 17; ++digits) {
    const std::string trial = common::text::number(value, digits);
    double back = 0;
    const std::from_chars_result read = std::from_chars(trial.data(), trial.data() + trial.size(), back);
    if (read.ec == std::errc::result_out_of_range || std::fpclassify(back) == FP_SUBNORMAL) break;
    if (read.ec == std::errc() && back == value) return trial;
  }
  return common::text::exact(value);
}

double node_number(const toml::node& node, const std::string& file, const std::string& key) {
  double value = 0;
  if (const auto* i = node.as_integer()) {
    value = static_cast<double>(i->get());
  } else if (const auto* f = node.as_floating_point()) {
    value = f->get();
  } else {
    throw common::InputError(file, key, "expected a number, got " + type_name(node));
  }
  if (!std::isfinite(value)) {
    throw common::InputError(file, key, "expected a finite number, got " + format_number(value));
  }
  return value;
}

void allow_tables(const toml::table& root, const std::string& file,
                  std::initializer_list<std::string_view> allowed) {
  for (const auto& [key, node] : root) {
    const std::string name(key.str());
    if (!contains(allowed, name)) {
      throw common::InputError(file, name,
                       "expected one of the tables " + join(allowed) + ", got unknown " +
                           (node.is_table() ? "table" : "top-level key"));
    }
    if (!node.is_table()) {
      throw common::InputError(file, name, "expected a table [" + name + "], got " + type_name(node));
    }
  }
}

TableReader::TableReader(const toml::table& table, std::string file, std::string prefix)
    : table_(table), file_(std::move(file)), prefix_(std::move(prefix)) {}

void TableReader::allow_only(std::initializer_list<std::string_view> allowed) const {
  for (const auto& [key, node] : table_) {
    if (!contains(allowed, key.str())) {
      (void)node;
      fail(key.str(), "expected one of the keys " + join(allowed) + ", got unknown key");
    }
  }
}

bool TableReader::has(std::string_view key) const { return table_.contains(key); }

std::string TableReader::key_name(std::string_view key) const {
  return prefix_.empty() ? std::string(key) : prefix_ + "." + std::string(key);
}

void TableReader::fail(std::string_view key, const std::string& expected) const {
  throw common::InputError(file_, key_name(key), expected);
}

const toml::node& TableReader::require(std::string_view key) const {
  const toml::node* node = table_.get(key);
  if (node == nullptr) fail(key, "expected a value, got a missing key");
  return *node;
}

double TableReader::number(std::string_view key) const {
  return node_number(require(key), file_, key_name(key));
}

std::optional<double> TableReader::optional_number(std::string_view key) const {
  if (!has(key)) return std::nullopt;
  return number(key);
}

std::optional<double> TableReader::number_or_keyword(std::string_view key,
                                                     std::string_view keyword) const {
  const toml::node& node = require(key);
  if (const auto* s = node.as_string()) {
    if (s->get() == keyword) return std::nullopt;
    fail(key, "expected a finite number or \"" + std::string(keyword) + "\", got " + type_name(node));
  }
  if (!node.is_number()) {
    fail(key, "expected a finite number or \"" + std::string(keyword) + "\", got " + type_name(node));
  }
  return node_number(node, file_, key_name(key));
}

std::int64_t TableReader::integer(std::string_view key) const {
  const toml::node& node = require(key);
  if (const auto* i = node.as_integer()) return i->get();
  fail(key, "expected an integer, got " + type_name(node));
}

std::string TableReader::string(std::string_view key) const {
  const toml::node& node = require(key);
  if (const auto* s = node.as_string()) return s->get();
  fail(key, "expected a string, got " + type_name(node));
}

bool TableReader::boolean(std::string_view key) const {
  const toml::node& node = require(key);
  if (const auto* b = node.as_boolean()) return b->get();
  fail(key, "expected a boolean (true or false), got " + type_name(node));
}

Eigen::VectorXd TableReader::vector(std::string_view key) const {
  const toml::node& node = require(key);
  const auto* array = node.as_array();
  if (array == nullptr) fail(key, "expected an array of numbers, got " + type_name(node));
  if (array->empty()) fail(key, "expected a non-empty array of numbers, got an empty array");
  Eigen::VectorXd out(static_cast<Eigen::Index>(array->size()));
  for (std::size_t i = 0; i < array->size(); ++i) {
    out(static_cast<Eigen::Index>(i)) =
        node_number((*array)[i], file_, key_name(key) + "[" + std::to_string(i) + "]");
  }
  return out;
}

Eigen::MatrixXd TableReader::matrix(std::string_view key) const {
  const toml::node& node = require(key);
  const auto* rows = node.as_array();
  const std::string expected = "expected a matrix (an array of rows, each an array of numbers)";
  if (rows == nullptr) fail(key, expected + ", got " + type_name(node));
  if (rows->empty()) fail(key, expected + ", got an empty array");
  std::size_t cols = 0;
  for (std::size_t r = 0; r < rows->size(); ++r) {
    const auto* row = (*rows)[r].as_array();
    if (row == nullptr) {
      fail(key, expected + ", got row " + std::to_string(r + 1) + " as " + type_name((*rows)[r]));
    }
    if (row->empty()) fail(key, expected + ", got row " + std::to_string(r + 1) + " empty");
    if (r == 0) {
      cols = row->size();
    } else if (row->size() != cols) {
      fail(key, "expected a matrix with rows of equal length, got row " + std::to_string(r + 1) +
                    " with " + std::to_string(row->size()) + " entries (row 1 has " +
                    std::to_string(cols) + ")");
    }
  }
  Eigen::MatrixXd out(static_cast<Eigen::Index>(rows->size()), static_cast<Eigen::Index>(cols));
  for (std::size_t r = 0; r < rows->size(); ++r) {
    const auto& row = *(*rows)[r].as_array();
    for (std::size_t c = 0; c < cols; ++c) {
      out(static_cast<Eigen::Index>(r), static_cast<Eigen::Index>(c)) = node_number(
          row[c], file_,
          key_name(key) + "[" + std::to_string(r) + "][" + std::to_string(c) + "]");
    }
  }
  return out;
}

TableReader TableReader::subtable(std::string_view key) const {
  const toml::node& node = require(key);
  const auto* t = node.as_table();
  if (t == nullptr) fail(key, "expected a table, got " + type_name(node));
  return TableReader(*t, file_, key_name(key));
}

std::filesystem::path resolve_relative(const std::filesystem::path& base_file, const std::string& relative) {
  const std::filesystem::path rel(relative);
  if (rel.is_absolute()) return rel.lexically_normal();
  return (base_file.parent_path() / rel).lexically_normal();
}

}  // namespace spoofguard::models::detail
