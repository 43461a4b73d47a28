#!/usr/bin/env bash
# The library-flag check must fail on a flag in a library's string literal: a fake tree with every
# area, then one violation at a time (and the things it must leave alone: comments, code, tools/).
set -euo pipefail
check="$1"
source "$(dirname "$0")/catches_support.sh"
make_tree() {
  area_tree 'const char* kKey = "out_dir";'
  printf 'app.add_flag("--emit-dead-reckoning", x, "help");\nthrow InputError(f, "--out", "e");\n' > "$tmp/tree/tools/src/main.cpp"
}
make_tree; expect 0 "a clean tree (tools/ may name its flags)" "$tmp/tree"
make_tree; echo 'std::string s = "pass --trust-declared-constants to write";' >> "$tmp/tree/synth/src/ok.cpp"; expect 1 "a flag in a synth message" "$tmp/tree"
make_tree; echo 'File(f, text, std::string option = "--out");' > "$tmp/tree/common/src/x.hpp"; expect 1 "a flag as a default argument in a header" "$tmp/tree"
make_tree; printf 'auto s = R"(\n  # run with --calibrate\n)";\n' >> "$tmp/tree/campaign/src/ok.cpp"; expect 1 "a flag in a raw string" "$tmp/tree"
make_tree; echo 'e << "see emit-dead-reckoning";' >> "$tmp/tree/verify/src/ok.cpp"; expect 1 "a dashed flag of a tool spelt without its dashes" "$tmp/tree"
make_tree; printf '// pass --out DIR\n/* or --json */\nint f(int n) { return --n; }\nchar c = '"'"'"'"'"'; int g(int n) { return n --x; }\n' >> "$tmp/tree/sim/src/ok.cpp"; expect 0 "comments, decrements, a quote character" "$tmp/tree"
make_tree; printf 'const char* q = "say \\"hi\\" with --out";\n' >> "$tmp/tree/sim/src/ok.cpp"; expect 1 "a flag after an escaped quote" "$tmp/tree"
make_tree; rm -rf "$tmp/tree/codegen"; expect 2 "an area missing" "$tmp/tree"
