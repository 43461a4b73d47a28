#include "header_literals.hpp"

#include <gtest/gtest.h>

#include <cctype>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace spoofguard::test_support {
namespace {

std::string strip_comments(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (std::size_t i = 0; i < s.size();) {
    if (s.compare(i, 2, "//") == 0) {
      while (i < s.size() && s[i] != '\n') ++i;
    } else if (s.compare(i, 2, "/*") == 0) {
      const std::size_t end = s.find("*/", i + 2);
      i = end == std::string::npos ? s.size() : end + 2;
      out += ' ';
    } else {
      out += s[i++];
    }
  }
  return out;
}

bool is_ident_start(char c) { return std::isalpha(static_cast<unsigned char>(c)) || c == '_'; }
bool is_ident(char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; }
bool is_digit(char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; }

void add_matrix(std::vector<double>& out, const nlohmann::json& m) {
  for (const auto& row : m) {
    for (const auto& x : row) out.push_back(x.get<double>());
  }
}

}  // namespace

std::vector<Literal> header_literals(const std::string& header_text) {
  const std::string code = strip_comments(header_text);
  const std::string opening = "kGains = {";
  const std::size_t begin = code.find(opening);
  const std::size_t end = code.find("};", begin == std::string::npos ? 0 : begin);
  if (begin == std::string::npos || end == std::string::npos) {
    ADD_FAILURE() << "no 'kGains = { ... };' in the header";
    return {};
  }
  std::vector<Literal> out;
  for (std::size_t i = begin + opening.size(); i < end;) {
    const char c = code[i];
    if (is_ident_start(c)) {
      while (i < end && is_ident(code[i])) ++i;
    } else if (is_digit(c) || ((c == '-' || c == '.') && i + 1 < end &&
                               (is_digit(code[i + 1]) || code[i + 1] == '.'))) {
      const char* first = code.c_str() + i;
      char* last = nullptr;
      const double value = std::strtod(first, &last);
      const std::size_t length = static_cast<std::size_t>(last - first);
      if (length == 0) {
        ADD_FAILURE() << "unparsable literal at " << code.substr(i, 20);
        return out;
      }
      out.push_back(Literal{code.substr(i, length), value});
      i += length;
    } else {
      ++i;
    }
  }
  return out;
}

std::vector<double> record_numbers(const nlohmann::json& record) {
  std::vector<double> out;
  const nlohmann::json& d = record.at("derived");
  out.push_back(d.at("dt").get<double>());
  for (const char* key : {"A", "C", "Phi", "A_ft", "correction_gain", "attack_gain",
                          "initial_state_map"}) {
    add_matrix(out, d.at(key));
  }
  const nlohmann::json& v = record.at("vehicle");
  for (const char* key : {"wheelbase", "v_max", "delta_max"}) out.push_back(v.at(key).get<double>());
  const nlohmann::json& c = record.at("controller");
  for (const char* key : {"k_d", "k_psi"}) out.push_back(c.at(key).get<double>());
  const nlohmann::json& a = record.at("alarm");
  for (const char* key : {"threshold", "clear_threshold", "on_steps", "off_steps"}) {
    out.push_back(a.at(key).get<double>());
  }
  return out;
}

std::string read_text_file(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  EXPECT_TRUE(in) << file;
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void expect_bit_identical(const std::string& header_text, const nlohmann::json& record,
                          const std::vector<double>& object_numbers) {
  const auto literals = header_literals(header_text);
  const std::vector<double> from_record = record_numbers(record);
  ASSERT_EQ(literals.size(), object_numbers.size());
  ASSERT_EQ(from_record.size(), object_numbers.size());
  for (std::size_t i = 0; i < literals.size(); ++i) {
    EXPECT_TRUE(same_bits(literals[i].value, object_numbers[i])) << i << ": " << literals[i].text;
    EXPECT_TRUE(same_bits(from_record[i], object_numbers[i])) << i << ": " << from_record[i];
  }
}

}  // namespace spoofguard::test_support
