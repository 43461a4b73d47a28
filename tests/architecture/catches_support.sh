# Shared by the *_catches.sh scripts, which run an architecture check on fake trees and require it
# to fail on each planted violation. Source it after setting `check` (the script under test).
# $tmp: a fresh folder removed on exit; kAreas: the areas of docs/design.md, bottom to top.
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
kAreas="common runtime models sim campaign verify codegen synth tools"
expect() {  # expect <exit code> <what> <arguments of the check...>
  local want="$1" what="$2"
  shift 2
  set +e; out=$(python3 "$check" "$@"); rc=$?; set -e
  if [ "$rc" -ne "$want" ]; then echo "FAIL ($what): exit $rc, expected $want: $out"; exit 1; fi
  echo "ok ($what): exit $rc ${out:+($out)}"
}
area_tree() {  # area_tree <line>: $tmp/tree with every area's src/ and include/spoofguard/<area>/, src/ok.cpp = <line>
  rm -rf "$tmp/tree"
  for area in $kAreas; do
    mkdir -p "$tmp/tree/$area/include/spoofguard/$area" "$tmp/tree/$area/src"
    echo "$1" > "$tmp/tree/$area/src/ok.cpp"
  done
}
