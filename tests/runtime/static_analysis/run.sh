#!/usr/bin/env bash
# Static analysis of the runtime (docs/firmware.md, "Static analysis"), one ctest test per tool:
#   run.sh clang-tidy|cppcheck SOURCE_DIR TOOL_EXECUTABLE [FILE EXPECTED_FINDING...]
# Without FILE: the tool over the runtime's translation units (below; every runtime header must be
# reached from them, checked here); zero findings in runtime/ (and in those files) pass. With FILE and the findings expected in it: the
# same configuration must fail on FILE and name each one (the analysis is known to bite).
# clang-tidy: the checks of clang-tidy.yaml. cppcheck: warning, style, performance, portability,
# every finding an error; shadowFunction is left out (a local named like a member function is not
# ambiguous in C++, and -Wshadow, which the firmware builds enforce, covers variables).
set -euo pipefail
tool=$1 source=$2 executable=$3
shift 3
command -v "$executable" >/dev/null || { echo "static analysis: $tool not found (scripts/install-deps installs it)"; exit 1; }
include="$source/runtime/include"
headers="$include/spoofguard/runtime"
# The runtime's translation units: every template for float and double (freestanding_check.cpp,
# through runtime.hpp), and the C API's C++ side defined on one loop (c_api_instance.cpp).
files=("$source/tests/runtime/freestanding_check.cpp" "$source/tests/runtime/static_analysis/c_api_instance.cpp")
if [ $# -gt 0 ]; then
  files=("$1")
  shift
else
  # Every runtime header must be reached from those files, or it would go unanalyzed.
  reached=$(cat "${files[@]}")
  for _ in 1 2 3; do
    for name in $(grep -ho '#include "spoofguard/runtime/[^"]*"' <<<"$reached" | sed 's|.*/||; s|"||' | sort -u); do
      reached+=$'\n'$(cat "$headers/$name")
    done
  done
  for header in "$headers"/*.hpp "$headers"/*.h; do
    [ -e "$header" ] || continue
    name=$(basename "$header")
    grep -q "#include \"spoofguard/runtime/$name\"" <<<"$reached" ||
      { echo "static analysis: $name is included by none of the analyzed files, so not analyzed"; exit 1; }
  done
fi
status=0
log=$(mktemp)
trap 'rm -f "$log"' EXIT
case "$tool" in
  clang-tidy)
    "$executable" --quiet --config-file="$source/tests/runtime/static_analysis/clang-tidy.yaml" "${files[@]}" -- \
      -std=c++17 -I"$include" -fno-exceptions -fno-rtti >"$log" 2>&1 || status=$?
    ;;
  cppcheck)
    "$executable" --enable=warning,style,performance,portability --std=c++17 --language=c++ --inline-suppr \
      --error-exitcode=1 --quiet -I"$include" --suppress=missingIncludeSystem --suppress=shadowFunction \
      --template='{file}:{line}: {severity}: {message} [{id}]' "${files[@]}" >"$log" 2>&1 || status=$?
    ;;
  *)
    echo "run.sh: unknown tool $tool"
    exit 2
    ;;
esac
grep -vE '^[0-9]+ warnings? generated\.$' "$log" || true
if [ $# -eq 0 ]; then
  [ "$status" -eq 0 ] || { echo "static analysis: $tool has findings in the runtime (above)"; exit 1; }
  echo "static analysis: $tool: no finding in the runtime headers (${#files[@]} translation units)"
  exit 0
fi
[ "$status" -ne 0 ] || { echo "static analysis: $tool passed ${files[0]}, which has findings"; exit 1; }
for expected in "$@"; do
  grep -qF "[$expected" "$log" || { echo "static analysis: $tool did not report $expected in ${files[0]}"; exit 1; }
done
echo "static analysis: $tool reported every planted finding ($*)"
