#!/usr/bin/env bash
# The layer check must fail on a backward arrow: a fake tree with every area, then one backward
# include, one backward link and one solver type in a public header, each on its own.
set -euo pipefail
check="$1"
source "$(dirname "$0")/catches_support.sh"
make_tree() {
  area_tree '#include "spoofguard/common/error.hpp"'
  echo '#include "spoofguard/runtime/observer.hpp"' > "$tmp/tree/runtime/src/ok.cpp"
  echo 'target_link_libraries(x PUBLIC spoofguard::models spoofguard::common)' > "$tmp/tree/sim/CMakeLists.txt"
}
make_tree; expect 0 "a clean tree" "$tmp/tree"
make_tree; echo '#include "spoofguard/sim/simulation.hpp"' >> "$tmp/tree/models/src/ok.cpp"; expect 1 "models includes sim" "$tmp/tree"
make_tree; echo '#include <spoofguard/synth/synthesis.hpp>' > "$tmp/tree/verify/include/spoofguard/verify/x.hpp"; expect 1 "verify includes synth" "$tmp/tree"
make_tree; echo 'target_link_libraries(y PRIVATE spoofguard::campaign)' >> "$tmp/tree/sim/CMakeLists.txt"; expect 1 "sim links campaign" "$tmp/tree"
make_tree; echo 'target_link_libraries(z PUBLIC spoofguard::heading_gains)' > "$tmp/tree/sim/CMakeLists.txt"; expect 1 "sim links a generated-gains target of tools" "$tmp/tree"
make_tree; echo 'Ipopt::TNLP* p;' > "$tmp/tree/synth/include/spoofguard/synth/x.hpp"; expect 1 "a solver type in a public header" "$tmp/tree"
make_tree; mkdir -p "$tmp/tree/models/sub"; echo 'target_link_libraries(w PRIVATE spoofguard_verify)' > "$tmp/tree/models/sub/CMakeLists.txt"; expect 1 "a nested CMakeLists links verify by its plain target name" "$tmp/tree"
make_tree; echo 'target_link_libraries(v PRIVATE spoofguard::nowhere)' >> "$tmp/tree/sim/CMakeLists.txt"; expect 1 "a link to a target of no known area" "$tmp/tree"
make_tree; echo '#include <nlopt.hpp>' > "$tmp/tree/verify/include/spoofguard/verify/y.hpp"; expect 1 "a solver header in a public header" "$tmp/tree"
make_tree; printf 'spoofguard_add_area(models\n  SOURCES src/a.cpp\n  PUBLIC spoofguard::sim)\n' > "$tmp/tree/models/CMakeLists.txt"; expect 1 "an area declared with spoofguard_add_area links sim" "$tmp/tree"
make_tree; rm -rf "$tmp/tree/codegen"; expect 1 "an area missing" "$tmp/tree"
