#!/usr/bin/env python3
"""The runtime's loops are bounded (docs/firmware.md, "Coding rules the runtime keeps"): no
`while`, `do` or `goto` in the given files, comments and string literals aside. A `for` runs over a
compile-time size or the path capacity; which bound a `for` has is for review, this check only
refuses the loop forms whose bound is a condition on data.

  check_loops.py FILE_OR_DIRECTORY...   exit 0: none; 1: each one printed; 2: unreadable
"""
import pathlib
import re
import sys

COMMENT_OR_LITERAL = re.compile(r'//[^\n]*|/\*.*?\*/|"(?:\\.|[^"\\\n])*"|\'(?:\\.|[^\'\\\n])*\'', re.DOTALL)
UNBOUNDED = re.compile(r"\b(while|do|goto)\b")


def blank(match):
    return re.sub(r"[^\n]", " ", match.group(0))


def main():
    files = []
    for argument in sys.argv[1:]:
        path = pathlib.Path(argument)
        files += sorted(p for p in path.rglob("*") if p.suffix in (".hpp", ".h", ".cpp")) if path.is_dir() else [path]
    if not files:
        print("check_loops: no file given", file=sys.stderr)
        return 2
    found = 0
    for file in files:
        try:
            code = COMMENT_OR_LITERAL.sub(blank, file.read_text(encoding="utf-8"))
        except OSError as error:
            print(f"check_loops: {file}: {error.strerror}", file=sys.stderr)
            return 2
        for number, line in enumerate(code.splitlines(), 1):
            for match in UNBOUNDED.finditer(line):
                print(f"{file}:{number}: '{match.group(1)}': a loop bounded by a condition on data, not by a size")
                found += 1
    return 1 if found else 0


if __name__ == "__main__":
    sys.exit(main())
