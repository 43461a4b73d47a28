#!/usr/bin/env python3
"""The layer rule of docs/design.md, checked by reading the tree: no area includes a header of, or
links a library of, an area above it, and no solver type appears in a public header.

usage: check_layers.py SOURCE_DIR   (exit 0: clean; 1: every violation printed, one per line)
"""
import pathlib
import re
import sys

# area -> the areas it may use (itself included). Arrows point downward only.
ALLOWED = {
    "common": {"common"},
    "runtime": {"runtime"},
    "models": {"models", "common", "runtime"},
    "sim": {"sim", "models", "common", "runtime"},
    "campaign": {"campaign", "sim", "models", "common", "runtime"},
    "verify": {"verify", "sim", "models", "common", "runtime"},
    "codegen": {"codegen", "models", "common", "runtime"},
    "synth": {"synth", "verify", "codegen", "sim", "models", "common", "runtime"},
    "tools": {"tools", "synth", "verify", "codegen", "campaign", "sim", "models", "common", "runtime"},
}
# CMake targets (spoofguard::<name>) that belong to an area without carrying its name.
TARGET_AREA = {"tool_support": "tools", "paper_gains": "tools", "heading_gains": "tools"}
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]spoofguard/(\w+)/', re.M)
LINK = re.compile(r"(?:target_link_libraries|spoofguard_add_area)\(([^)]*)\)", re.S)
TARGET = re.compile(r"\bspoofguard(?:::|_)(\w+)")
SOLVER_TYPE = re.compile(r"\bIpopt::|\bnlopt::|\bcholmod_|\bnlopt_opt\b|#\s*include\s*[<\"](?:coin/|coin-or/)?(?:Ip\w+\.hpp|nlopt\.hpp?|cholmod\.h|suitesparse/)")


def violations(root: pathlib.Path):
    found = []
    for area, allowed in ALLOWED.items():
        folder = root / area
        if not folder.is_dir():
            found.append(f"{area}/: the area is missing")
            continue
        for source in sorted(folder.rglob("*")):
            if source.suffix not in (".hpp", ".cpp", ".h"):
                continue
            text = source.read_text(encoding="utf-8", errors="replace")
            for used in INCLUDE.findall(text):
                used_area = TARGET_AREA.get(used, used)
                if used_area in ALLOWED and used_area not in allowed:
                    found.append(f"{source.relative_to(root)}: includes spoofguard/{used}/ ({area} may use {', '.join(sorted(allowed))})")
            public = (folder / "include") in source.parents
            if public and SOLVER_TYPE.search(text):
                found.append(f"{source.relative_to(root)}: a solver type in a public header")
        for cmake in sorted(folder.rglob("CMakeLists.txt")):
            for args in LINK.findall(cmake.read_text(encoding="utf-8")):
                for target in TARGET.findall(args):
                    used_area = TARGET_AREA.get(target, target)
                    if used_area not in ALLOWED:
                        found.append(f"{cmake.relative_to(root)}: links spoofguard {target}, a target of no known area")
                    elif used_area not in allowed:
                        found.append(f"{cmake.relative_to(root)}: links spoofguard::{target} ({area} may use {', '.join(sorted(allowed))})")
    return found


def main() -> int:
    if len(sys.argv) != 2:
        print(__doc__.strip().splitlines()[-1], file=sys.stderr)
        return 2
    found = violations(pathlib.Path(sys.argv[1]))
    for line in found:
        print(line)
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
