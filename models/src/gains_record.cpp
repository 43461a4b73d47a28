#include "spoofguard/models/gains_record.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "spoofguard/common/error.hpp"
#include "spoofguard/common/input_file.hpp"
#include "spoofguard/common/sha256.hpp"

namespace spoofguard::models {
namespace {

using json = nlohmann::json;
using common::InputError;

// "line L, column C (byte B)" of a 1-based byte offset as the parser reports it.
std::string position(const std::string& bytes, std::size_t byte) {
  std::size_t line = 1, column = 1;
  const std::size_t end = std::min(byte > 0 ? byte - 1 : 0, bytes.size());
  for (std::size_t i = 0; i < end; ++i) {
    if (bytes[i] == '\n') {
      ++line;
      column = 1;
    } else {
      ++column;
    }
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(column) + " (byte " +
         std::to_string(byte) + ")";
}

// First pass over the text (SAX): syntax errors and number overflow (1e999) with their byte
// position and the key being read, and duplicate keys (which the DOM parser would silently merge).
class ValidatingSax : public nlohmann::json_sax<json> {
 public:
  explicit ValidatingSax(const std::string& file, const std::string& bytes)
      : file_(file), bytes_(bytes) {}

  bool null() override { return value(); }
  bool boolean(bool) override { return value(); }
  bool number_integer(number_integer_t) override { return value(); }
  bool number_unsigned(number_unsigned_t) override { return value(); }
  bool number_float(number_float_t, const string_t&) override { return value(); }
  bool string(string_t&) override { return value(); }
  bool binary(binary_t&) override { return value(); }
  bool start_object(std::size_t) override {
    value();
    frames_.push_back(Frame{true, {}, -1, {}});
    return true;
  }
  bool key(string_t& k) override {
    Frame& f = frames_.back();
    f.key = k;
    if (!f.keys.insert(k).second) {
      throw common::InputError(file_, path(), "expected each key once in an object, got it twice");
    }
    return true;
  }
  bool end_object() override {
    frames_.pop_back();
    return true;
  }
  bool start_array(std::size_t) override {
    value();
    frames_.push_back(Frame{false, {}, -1, {}});
    return true;
  }
  bool end_array() override {
    frames_.pop_back();
    return true;
  }
  bool parse_error(std::size_t byte, const std::string& token,
                   const nlohmann::detail::exception& ex) override {
    // The failing token is the next element of the innermost array, if any.
    if (!frames_.empty() && !frames_.back().object) ++frames_.back().index;
    const std::string at = path().empty() ? "" : path() + " at ";
    if (ex.id == 406) {  // out_of_range.406: number overflow, e.g. 1e999; `byte` is its last char
      const std::size_t start = byte >= token.size() ? byte - token.size() + 1 : byte;
      throw common::InputError(file_, at + position(bytes_, start),
                       "expected a finite number, got '" + token + "' (overflows a double)");
    }
    const std::string where = at + position(bytes_, byte);
    std::string what = ex.what();
    // "[json.exception.parse_error.101] parse error at line 1, column 5: syntax error ..." -> tail
    const std::size_t colon = what.find(": ");
    if (colon != std::string::npos) what = what.substr(colon + 2);
    throw common::InputError(file_, where, "expected valid JSON, got " + what);
  }

 private:
  struct Frame {
    bool object;
    std::string key;
    long index;
    std::set<std::string> keys;
  };
  bool value() {
    if (!frames_.empty() && !frames_.back().object) ++frames_.back().index;
    return true;
  }
  std::string path() const {
    std::string out;
    for (const Frame& f : frames_) {
      if (f.object) {
        out += (out.empty() ? "" : ".") + f.key;
      } else if (f.index >= 0) {
        out += "[" + std::to_string(f.index) + "]";
      }
    }
    return out;
  }

  std::string file_;
  const std::string& bytes_;
  std::vector<Frame> frames_;
};

std::string type_of(const json& j) {
  if (j.is_number()) return "number " + j.dump();
  if (j.is_string()) return "string " + j.dump();
  if (j.is_boolean()) return std::string("boolean ") + (j.get<bool>() ? "true" : "false");
  if (j.is_null()) return "null";
  if (j.is_array()) return "an array of " + std::to_string(j.size());
  if (j.is_object()) return "an object";
  return j.type_name();
}

Eigen::MatrixXd read_matrix(const std::string& file, const json& root, const std::string& key,
                            Eigen::Index rows, Eigen::Index cols, const std::string& what) {
  const std::string expect = "expected a " + std::to_string(rows) + " x " + std::to_string(cols) +
                             " array of rows of finite numbers (" + what + ")";
  const auto it = root.find(key);
  if (it == root.end()) throw common::InputError(file, key, expect + ", got nothing (missing key)");
  const json& j = *it;
  if (!j.is_array()) throw common::InputError(file, key, expect + ", got " + type_of(j));
  if (static_cast<Eigen::Index>(j.size()) != rows) {
    throw common::InputError(file, key, expect + ", got " + std::to_string(j.size()) + " rows");
  }
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index i = 0; i < rows; ++i) {
    const json& row = j[static_cast<std::size_t>(i)];
    const std::string row_key = key + "[" + std::to_string(i) + "]";
    if (!row.is_array()) {
      throw common::InputError(file, row_key,
                       "expected a row of " + std::to_string(cols) + " numbers, got " + type_of(row));
    }
    if (static_cast<Eigen::Index>(row.size()) != cols) {
      throw common::InputError(file, row_key,
                       "expected a row of " + std::to_string(cols) + " numbers (" + what +
                           "), got " + std::to_string(row.size()));
    }
    for (Eigen::Index c = 0; c < cols; ++c) {
      const json& x = row[static_cast<std::size_t>(c)];
      const std::string x_key = row_key + "[" + std::to_string(c) + "]";
      if (!x.is_number()) {
        throw common::InputError(file, x_key, "expected a finite number, got " + type_of(x));
      }
      const double value = x.get<double>();
      if (!std::isfinite(value)) {
        throw common::InputError(file, x_key, "expected a finite number, got " + x.dump());
      }
      m(i, c) = value;
    }
  }
  return m;
}

enum class Sign { kAny, kNonNegative, kPositive };

// An optional finite number of the given sign.
std::optional<double> read_optional_number(const std::string& file, const json& root,
                                           const std::string& key, Sign sign) {
  const auto it = root.find(key);
  if (it == root.end()) return std::nullopt;
  const std::string expect = sign == Sign::kPositive      ? "expected a finite number > 0"
                             : sign == Sign::kNonNegative ? "expected a finite number >= 0"
                                                          : "expected a finite number";
  if (!it->is_number()) throw common::InputError(file, key, expect + ", got " + type_of(*it));
  const double value = it->get<double>();
  const bool sign_ok = sign == Sign::kPositive ? value > 0 : sign == Sign::kNonNegative ? value >= 0 : true;
  if (!std::isfinite(value) || !sign_ok) throw common::InputError(file, key, expect + ", got " + it->dump());
  return value;
}

}  // namespace

GainsRecord load_gains_record(const std::filesystem::path& file, const models::Model& model) {
  GainsRecord record =
      parse_gains_record(common::read_input_file(file, "gains record (JSON)"), file.string(), model);
  record.source = file;
  return record;
}

GainsRecord parse_gains_record(std::string_view json_text, const std::string& file_label,
                               const models::Model& model) {
  const std::string& label = file_label;
  const std::string bytes(json_text);

  ValidatingSax sax(label, bytes);
  json::sax_parse(bytes, &sax);  // throws InputError on the first problem
  const json root = json::parse(bytes);

  if (!root.is_object()) {
    throw common::InputError(label, "(top level)", "expected a JSON object {\"model\", \"K\", \"L\", \"Q\"}, got " +
                                               type_of(root));
  }
  const auto name = root.find("model");
  if (name == root.end()) {
    throw common::InputError(label, "model", "expected the model name \"" + model.name + "\", got nothing (missing key)");
  }
  if (!name->is_string()) {
    throw common::InputError(label, "model", "expected the model name \"" + model.name + "\" (a string), got " +
                                         type_of(*name));
  }
  if (name->get<std::string>() != model.name) {
    throw common::InputError(label, "model",
                     "expected \"" + model.name + "\"" +
                         (model.source.empty() ? std::string()
                                               : " (the name in " + model.source.string() + ")") +
                         ", got \"" + name->get<std::string>() + "\"");
  }

  const Eigen::Index p = model.p(), m = model.m();
  GainsRecord record;
  record.model_name = model.name;
  record.K = read_matrix(label, root, "K", p, p, "p x p, p = n + m");
  record.L = read_matrix(label, root, "L", m, p, "m x p");
  record.Q = read_matrix(label, root, "Q", p, p, "p x p, p = n + m");
  // (35): epsilon1, epsilon2 >= 0 (S-procedure multipliers), nu > 0 (alpha_min of (32) divides by it).
  record.epsilon1 = read_optional_number(label, root, "epsilon1", Sign::kNonNegative);
  record.epsilon2 = read_optional_number(label, root, "epsilon2", Sign::kNonNegative);
  record.nu = read_optional_number(label, root, "nu", Sign::kPositive);
  record.rho = read_optional_number(label, root, "rho", Sign::kAny);
  record.beta = read_optional_number(label, root, "beta", Sign::kAny);
  record.eta = read_optional_number(label, root, "eta", Sign::kAny);
  record.source = file_label;
  record.source_sha256 = common::sha256_hex(bytes);
  return record;
}

}  // namespace spoofguard::models
