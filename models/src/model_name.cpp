#include "spoofguard/models/model_name.hpp"

namespace spoofguard::models {

namespace {

bool is_alpha(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; }
bool is_digit(char c) { return c >= '0' && c <= '9'; }

// C++ keywords, the contextual ones a namespace should not take, and the namespaces the generated
// header itself opens or refers to.
bool is_taken(std::string_view name) {
  static constexpr std::string_view kTaken[] = {
      "alignas", "alignof", "and", "and_eq", "asm", "auto", "bitand", "bitor", "bool", "break",
      "case", "catch", "char", "char8_t", "char16_t", "char32_t", "class", "compl", "concept",
      "const", "consteval", "constexpr", "constinit", "const_cast", "continue", "co_await",
      "co_return", "co_yield", "decltype", "default", "delete", "do", "double", "dynamic_cast",
      "else", "enum", "explicit", "export", "extern", "false", "float", "for", "friend", "goto",
      "if", "inline", "int", "long", "mutable", "namespace", "new", "noexcept", "not", "not_eq",
      "nullptr", "operator", "or", "or_eq", "private", "protected", "public", "register",
      "reinterpret_cast", "requires", "return", "short", "signed", "sizeof", "static",
      "static_assert", "static_cast", "struct", "switch", "template", "this", "thread_local",
      "throw", "true", "try", "typedef", "typeid", "typename", "union", "unsigned", "using",
      "virtual", "void", "volatile", "wchar_t", "while", "xor", "xor_eq", "final", "override",
      "import", "module", "std", "runtime"};
  for (std::string_view taken : kTaken) {
    if (name == taken) return true;
  }
  return false;
}

}  // namespace

std::string model_name_problem(std::string_view name) {
  if (name.empty()) return "non-empty";
  if (!is_alpha(name.front())) return "starting with a letter or '_'";
  for (char c : name) {
    if (!is_alpha(c) && !is_digit(c)) return "letters, digits and '_' only";
  }
  if (name.find("__") != std::string_view::npos) return "no '__', reserved";
  if (name.size() >= 2 && name[0] == '_' && name[1] >= 'A' && name[1] <= 'Z') {
    return "not '_' followed by an upper-case letter, reserved";
  }
  if (is_taken(name)) return "not a keyword or a name the header uses";
  return "";
}

}  // namespace spoofguard::models
