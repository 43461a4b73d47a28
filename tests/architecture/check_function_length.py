#!/usr/bin/env python3
"""No function of the shipped code (every area, examples, benchmarks; not tests/) runs past LIMIT
lines from the line of its opening brace to the line of its closing brace: a longer one is split
at its own sections (docs/design.md, conventions).

usage: check_function_length.py SOURCE_DIR [LIMIT]   (exit 0: none; 1: each one printed)

The scan is lexical: comments and string literals are blanked, then a '{' at namespace or class
scope whose statement holds a '(' (and is not `namespace`, `class`, `struct`, `enum`, `union`, or
an initializer `= {`) opens a function body; lambdas and blocks inside it count toward it.
"""
import pathlib
import re
import subprocess
import sys


def blank_comments_and_literals(src: str) -> str:
    out, i, n = [], 0, len(src)
    while i < n:
        if src.startswith("//", i):
            j = src.find("\n", i)
            i = n if j < 0 else j
            continue
        if src.startswith("/*", i):
            j = src.find("*/", i + 2)
            j = n if j < 0 else j + 2
            out.append("\n" * src.count("\n", i, j))
            i = j
            continue
        raw = re.match(r'R"([^(\s]*)\(', src[i:i + 20])
        if raw and (i == 0 or not (src[i - 1].isalnum() or src[i - 1] == "_")):
            end = src.find(")" + raw.group(1) + '"', i)
            j = n if end < 0 else end + len(raw.group(1)) + 2
            out.append('""' + "\n" * src.count("\n", i, j))
            i = j
            continue
        c = src[i]
        if c in "\"'" and not (c == "'" and i > 0 and src[i - 1].isdigit()):  # 1'000 digit separators
            j = i + 1
            while j < n and src[j] != c and src[j] != "\n":
                j += 2 if src[j] == "\\" else 1
            out.append(c + c)
            i = j + 1
            continue
        out.append(c)
        i += 1
    return "".join(out)


NOT_A_FUNCTION = re.compile(r"\b(namespace|class|struct|enum|union)\b[^()]*$|=\s*$")


def long_functions(text: str, limit: int):
    found, stack, statement, line = [], [], "", 1
    for ch in blank_comments_and_literals(text):
        if ch == "\n":
            line += 1
        if ch == "{":
            head = statement.strip()
            inside_function = any(kind == "function" for kind, _, _ in stack)
            is_function = not inside_function and "(" in head and not NOT_A_FUNCTION.search(head)
            stack.append(("function" if is_function else "block", line, " ".join(head.split())[-70:]))
            statement = ""
        elif ch == "}":
            if stack:
                kind, start, head = stack.pop()
                if kind == "function" and line - start + 1 > limit:
                    found.append((line - start + 1, start, head))
            statement = ""
        elif ch == ";":
            statement = ""
        else:
            statement += ch
    return found


def main() -> int:
    if len(sys.argv) not in (2, 3):
        print(__doc__.strip().splitlines()[3], file=sys.stderr)
        return 2
    root = pathlib.Path(sys.argv[1])
    limit = int(sys.argv[2]) if len(sys.argv) == 3 else 100
    listed = subprocess.run(["git", "-C", str(root), "ls-files", "*.cpp", "*.hpp", "*.h"],
                            capture_output=True, text=True)
    files = listed.stdout.split() if listed.returncode == 0 else []
    if not files:  # not a git checkout (a source archive): scan the tree
        files = [str(p.relative_to(root)) for p in root.rglob("*") if p.suffix in (".cpp", ".hpp", ".h")]
    report = []
    for name in files:
        if name.startswith(("tests/", "build/")):
            continue
        for length, start, head in long_functions((root / name).read_text(encoding="utf-8", errors="replace"), limit):
            report.append((length, f"{name}:{start}: {length} lines (limit {limit}): {head}"))
    for _, text in sorted(report, reverse=True):
        print(text)
    return 1 if report else 0


if __name__ == "__main__":
    sys.exit(main())
