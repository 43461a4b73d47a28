#!/usr/bin/env python3
"""Library code never names a command-line flag (docs/design.md, "Options validate() themselves;
tools translate fields to flags").

Usage: check_library_flags.py SOURCE_DIR

Reads every .cpp/.hpp/.h under the library areas (everything but tools/ and tests/) and fails
(exit 1, one line per finding: file:line: the literal) on a C++ string literal that contains a
flag, "--" followed by a letter ("--out", "pass --emit-dead-reckoning"), or the name of a flag of a
tool spelt without its dashes when that name has a dash of its own ("emit-dead-reckoning"; the
tools' flags are read from their add_option/add_flag calls in tools/). A library names the option
field or the argument instead, and the tool's OptionFlags table turns it into the flag. Comments
are not string literals and are not checked. Exit 2 when SOURCE_DIR is not a spoofguard tree.
"""
import pathlib
import re
import sys

LIBRARY_AREAS = ["common", "runtime", "models", "sim", "campaign", "verify", "codegen", "synth"]
SOURCE_SUFFIXES = {".cpp", ".hpp", ".h"}
FLAG = re.compile(r"--[A-Za-z]")
TOOL_FLAG = re.compile(r"""add_(?:option|flag)\(\s*"([^"]+)\"""")


def string_literals(text):
    """Yields (line, literal body) for every string literal of C++ source `text`, skipping comments
    and character literals; raw strings R"delim(...)delim" included."""
    i, line, n = 0, 1, len(text)
    while i < n:
        c = text[i]
        if c == "\n":
            line += 1
            i += 1
        elif text.startswith("//", i):
            end = text.find("\n", i)
            i = n if end < 0 else end
        elif text.startswith("/*", i):
            end = text.find("*/", i + 2)
            end = n if end < 0 else end + 2
            line += text.count("\n", i, end)
            i = end
        elif c == "R" and i + 1 < n and text[i + 1] == '"' and not (i > 0 and (text[i - 1].isalnum() or text[i - 1] == "_")):
            open_paren = text.find("(", i + 2)
            delimiter = text[i + 2:open_paren]
            close = text.find(")" + delimiter + '"', open_paren)
            close = n if close < 0 else close
            yield line, text[open_paren + 1:close]
            end = close + len(delimiter) + 2
            line += text.count("\n", i, end)
            i = end
        elif c in "\"'":
            j = i + 1
            while j < n and text[j] != c and text[j] != "\n":
                j += 2 if text[j] == "\\" else 1
            if c == '"':
                yield line, text[i + 1:j]
            i = j + 1
        else:
            i += 1


def tool_flag_names(root):
    """The dashed names of the tools' flags without their leading dashes ("emit-dead-reckoning")."""
    names = set()
    for path in (root / "tools").rglob("*"):
        if path.suffix in SOURCE_SUFFIXES:
            for spec in TOOL_FLAG.findall(path.read_text(errors="replace")):
                for flag in spec.split(","):
                    flag = flag.strip()
                    if flag.startswith("--") and "-" in flag[2:]:
                        names.add(flag[2:])
    return names


def main():
    if len(sys.argv) != 2:
        print(__doc__.strip().splitlines()[2], file=sys.stderr)
        return 2
    root = pathlib.Path(sys.argv[1])
    missing = [area for area in LIBRARY_AREAS + ["tools"] if not (root / area).is_dir()]
    if missing:
        print(f"check_library_flags: {root}: not a spoofguard tree (no {', '.join(missing)})", file=sys.stderr)
        return 2
    dashed = tool_flag_names(root)
    findings = []
    for area in LIBRARY_AREAS:
        for path in sorted((root / area).rglob("*")):
            if path.suffix not in SOURCE_SUFFIXES:
                continue
            for line, literal in string_literals(path.read_text(errors="replace")):
                names = [name for name in dashed if name in literal]
                if FLAG.search(literal) or names:
                    findings.append(f"{path.relative_to(root)}:{line}: \"{literal}\" names a command-line flag; "
                                    "name the option field or the argument, and let the tool's OptionFlags "
                                    "table translate it")
    for finding in findings:
        print(finding)
    return 1 if findings else 0


if __name__ == "__main__":
    sys.exit(main())
