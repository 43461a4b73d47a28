#pragma once
// Private helpers for strict TOML reading (model and scenario files). Every failure is an
// InputError naming the file, the dotted key and what was expected.
#include <toml++/toml.h>

#include <Eigen/Dense>
#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>

#include "spoofguard/common/error.hpp"

namespace spoofguard::models::detail {

/// Parses TOML text; a syntax error becomes InputError(label, "line L, column C", ...).
toml::table parse_toml(std::string_view text, const std::string& label);

/// Human-readable TOML type name ("string", "integer", "table", ...).
std::string type_name(const toml::node& node);

/// The shortest text of `value` ("%.<d>g", d = 1..17) that reads back to it, for messages;
/// 17 digits for subnormal values. "nan", "inf", "-inf" for non-finite ones.
std::string format_number(double value);

/// A view of one TOML table with its dotted name, for strict reading.
class TableReader {
 public:
  TableReader(const toml::table& table, std::string file, std::string prefix);

  /// Throws for any key of the table that is not in `allowed` ("unknown key").
  void allow_only(std::initializer_list<std::string_view> allowed) const;

  bool has(std::string_view key) const;
  std::string key_name(std::string_view key) const;  // "prefix.key"
  const std::string& file() const { return file_; }
  const std::string& prefix() const { return prefix_; }
  const toml::table& table() const { return table_; }

  [[noreturn]] void fail(std::string_view key, const std::string& expected) const;

  const toml::node& require(std::string_view key) const;  // missing -> InputError

  /// A finite number (TOML integer or float).
  double number(std::string_view key) const;
  std::optional<double> optional_number(std::string_view key) const;
  /// A finite number, or the string `keyword` (-> nullopt).
  std::optional<double> number_or_keyword(std::string_view key, std::string_view keyword) const;
  std::int64_t integer(std::string_view key) const;
  std::string string(std::string_view key) const;
  bool boolean(std::string_view key) const;
  /// A non-empty array of finite numbers.
  Eigen::VectorXd vector(std::string_view key) const;
  /// A non-empty array of equally long, non-empty arrays of finite numbers (row-major).
  Eigen::MatrixXd matrix(std::string_view key) const;
  /// A sub-table (throws if missing or not a table).
  TableReader subtable(std::string_view key) const;

 private:
  const toml::table& table_;
  std::string file_;
  std::string prefix_;
};

/// Reads one finite number from a node; `key` is the dotted name used in messages.
double node_number(const toml::node& node, const std::string& file, const std::string& key);

/// A file name from a file, relative to that file's folder (absolute names are kept).
std::filesystem::path resolve_relative(const std::filesystem::path& base_file, const std::string& relative);

/// Throws for any top-level table that is not in `allowed`, and for top-level plain values.
void allow_tables(const toml::table& root, const std::string& file,
                  std::initializer_list<std::string_view> allowed);

}  // namespace spoofguard::models::detail
