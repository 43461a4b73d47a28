#!/usr/bin/env bash
# The layer check must fail on a backward arrow: a fake tree with every area, then one backward
# include, one backward link and one solver type in a public header, each on its own.
set -euo pipefail
check="$1"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
make_tree() {
  rm -rf "$tmp/tree"
  for area in common runtime models sim campaign verify codegen synth tools; do
    mkdir -p "$tmp/tree/$area/include/spoofguard/$area" "$tmp/tree/$area/src"
    echo '#include "spoofguard/common/error.hpp"' > "$tmp/tree/$area/src/ok.cpp"
  done
  echo '#include "spoofguard/runtime/observer.hpp"' > "$tmp/tree/runtime/src/ok.cpp"
  echo 'target_link_libraries(x PUBLIC spoofguard::models spoofguard::common)' > "$tmp/tree/sim/CMakeLists.txt"
}
expect() {  # expect <0|1> <what>
  set +e; out=$(python3 "$check" "$tmp/tree"); rc=$?; set -e
  if [ "$rc" -ne "$1" ]; then echo "FAIL ($2): exit $rc, expected $1: $out"; exit 1; fi
  echo "ok ($2): exit $rc ${out:+($out)}"
}
make_tree; expect 0 "a clean tree"
make_tree; echo '#include "spoofguard/sim/simulation.hpp"' >> "$tmp/tree/models/src/ok.cpp"; expect 1 "models includes sim"
make_tree; echo '#include <spoofguard/synth/synthesis.hpp>' > "$tmp/tree/verify/include/spoofguard/verify/x.hpp"; expect 1 "verify includes synth"
make_tree; echo 'target_link_libraries(y PRIVATE spoofguard::campaign)' >> "$tmp/tree/sim/CMakeLists.txt"; expect 1 "sim links campaign"
make_tree; echo 'target_link_libraries(z PUBLIC spoofguard::heading_gains)' > "$tmp/tree/sim/CMakeLists.txt"; expect 1 "sim links a generated-gains target of tools"
make_tree; echo 'Ipopt::TNLP* p;' > "$tmp/tree/synth/include/spoofguard/synth/x.hpp"; expect 1 "a solver type in a public header"
make_tree; mkdir -p "$tmp/tree/models/sub"; echo 'target_link_libraries(w PRIVATE spoofguard_verify)' > "$tmp/tree/models/sub/CMakeLists.txt"; expect 1 "a nested CMakeLists links verify by its plain target name"
make_tree; echo 'target_link_libraries(v PRIVATE spoofguard::nowhere)' >> "$tmp/tree/sim/CMakeLists.txt"; expect 1 "a link to a target of no known area"
make_tree; echo '#include <nlopt.hpp>' > "$tmp/tree/verify/include/spoofguard/verify/y.hpp"; expect 1 "a solver header in a public header"
make_tree; printf 'spoofguard_add_area(models\n  SOURCES src/a.cpp\n  PUBLIC spoofguard::sim)\n' > "$tmp/tree/models/CMakeLists.txt"; expect 1 "an area declared with spoofguard_add_area links sim"
make_tree; rm -rf "$tmp/tree/codegen"; expect 1 "an area missing"
