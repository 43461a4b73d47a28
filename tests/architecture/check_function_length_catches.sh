#!/usr/bin/env bash
# The length check must catch a function one line over the limit and pass one at the limit, and
# count a body with braces in strings, comments and lambdas correctly.
set -euo pipefail
check="$1"
source "$(dirname "$0")/catches_support.sh"
mkdir -p "$tmp/src"
function_of() {  # function_of <name> <lines from '{' to '}' inclusive>
  echo "int $1(int a) {"
  for ((i = 0; i < $2 - 2; ++i)); do echo "  a += [](int b) { return b + 1; }(a);  // { not a brace \"}\""; done
  echo "}"
}
{ function_of at_the_limit 100; echo 'const char* s = "{{{";'; } > "$tmp/src/a.cpp"; expect 0 "100 lines with braces in strings, comments and lambdas" "$tmp" 100
function_of one_over 101 > "$tmp/src/b.cpp"; expect 1 "101 lines" "$tmp" 100
rm "$tmp/src/b.cpp"; printf 'namespace x {\nstruct S {\n' > "$tmp/src/c.hpp"; function_of member 101 | sed 's/^/  /' >> "$tmp/src/c.hpp"; printf '};\n}\n' >> "$tmp/src/c.hpp"
expect 1 "a 101-line member function inside a namespace and a class" "$tmp" 100
