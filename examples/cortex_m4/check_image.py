#!/usr/bin/env python3
"""Inspects a linked firmware image (docs/firmware.md, "What CI checks").

1. No heap, exceptions or RTTI anywhere in the image: no symbol (defined or referenced) of malloc,
   free, operator new/delete, the C++ exception ABI, the unwinder, or type_info.
2. The step path: every function reachable by direct calls and tail calls from the tick entry
   (default spoofguard_tick), from the disassembly. None of them may be a double-precision
   soft-float helper (__aeabi_d*, __*df*): the Cortex-M4F FPU is single precision.
3. Sizes: the code of one step (the reachable functions except the C/math library), the library
   functions it calls, and the state objects (nm sizes). Budgets: step code <= --max-step-code,
   state <= --max-state bytes.

Exit 0 when everything holds, 1 when a check fails, 2 on bad usage or a missing tool. Prints a
table; --json FILE also writes the figures.
"""
import argparse
import json
import re
import shutil
import subprocess
import sys

FORBIDDEN = [
    (re.compile(r"^_?(malloc|free|calloc|realloc|memalign|posix_memalign|aligned_alloc|_malloc_r|_free_r|_calloc_r|_realloc_r|_sbrk|_sbrk_r)$"), "heap"),
    (re.compile(r"^_Zn[wa]"), "operator new"),
    (re.compile(r"^_Zd[la]"), "operator delete"),
    (re.compile(r"^__cxa_"), "C++ exception/runtime ABI"),
    (re.compile(r"^_Unwind_|^__gnu_unwind|^__aeabi_unwind_cpp_pr"), "unwinder"),
    (re.compile(r"^__gxx_personality"), "exception personality"),
    (re.compile(r"^_ZT[IS]"), "RTTI (type_info)"),
    (re.compile(r"^_ZSt9terminate|^_ZSt17__throw_"), "std::terminate / throw helpers"),
]
# Double-precision helpers of libgcc's soft-float and the ARM EABI run-time.
DOUBLE_HELPER = re.compile(r"^(__aeabi_d\w+|__aeabi_(f|i|ui|l|ul)2d|__(add|sub|mul|div|neg)df3|"
                           r"__(eq|ne|lt|le|gt|ge|un|cmp)df2|__extendsfdf2|__truncdfsf2|__fix(uns)?df[sdt]i|"
                           r"__float(un)?[sdt]idf)$")
# Functions of the C and math libraries: reported beside the step code, not counted in it.
LIBRARY = re.compile(r"^(__ieee754_|__kernel_|__math_|__errno|__aeabi_|__\w+[sd]f\d|memcpy|memset|memmove|"
                     r"(sin|cos|tan|atan2|atan|sqrt|fabs|floor|ceil|fmod|remainder|hypot|exp|log|pow|copysign|scalbn|rint|"
                     r"__sin|__cos|__tan|__rem_pio2|__rem_pio2_large|__math_invalid|__math_oflow|__math_uflow|"
                     r"__math_divzero|__math_xflow|__sincosf|sincos)f?\w*$)")
BRANCH = re.compile(r"^\s*[0-9a-f]+:\s+(?:[0-9a-f]{4}\s+)*(?:[0-9a-f]{4}\s+)?\s*(bl|blx|b|b\.w|b\.n|bx)\w*(?:\.\w+)?\s+[0-9a-f]+\s+<([^>+]+)(?:\+0x[0-9a-f]+)?>")
FUNCTION = re.compile(r"^([0-9a-f]+) <([^>]+)>:$")


def run(tool, *args):
    try:
        return subprocess.run([tool, *args], check=True, capture_output=True, text=True).stdout
    except FileNotFoundError:
        sys.exit(f"check_image: {tool}: not found (install gcc-arm-none-eabi: scripts/install-deps)")
    except subprocess.CalledProcessError as error:
        sys.exit(f"check_image: {tool} {' '.join(args)} failed: {error.stderr.strip()}")


def demangle(tool, names):
    if not names:
        return {}
    out = subprocess.run([tool], input="\n".join(names), capture_output=True, text=True, check=True).stdout
    return dict(zip(names, out.splitlines()))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("elf")
    parser.add_argument("--prefix", default="arm-none-eabi-", help="binutils prefix (default arm-none-eabi-)")
    parser.add_argument("--entry", default="spoofguard_tick", help="the tick function (default spoofguard_tick)")
    parser.add_argument("--state", action="append", default=[],
                        help="substring of a state object's name (demangled); repeatable "
                             "(default g_spoofguard_loop)")
    parser.add_argument("--report-object", action="append", default=[],
                        help="substring of an object reported but not counted as state (default g_spoofguard_path)")
    parser.add_argument("--max-step-code", type=int, default=4096)
    parser.add_argument("--max-state", type=int, default=512)
    parser.add_argument("--json", help="also write the figures to this file")
    args = parser.parse_args()
    state_patterns = args.state or ["g_spoofguard_loop"]
    report_patterns = args.report_object or ["g_spoofguard_path"]
    for tool in ("nm", "objdump", "c++filt", "size"):
        if shutil.which(args.prefix + tool) is None:
            print(f"check_image: {args.prefix}{tool}: not found (scripts/install-deps installs gcc-arm-none-eabi)",
                  file=sys.stderr)
            return 2

    # --- symbols: every defined and undefined name, with sizes ---
    symbols = {}  # name -> (type, size)
    for line in run(args.prefix + "nm", "-S", args.elf).splitlines():
        parts = line.split()
        if len(parts) == 4:
            symbols[parts[3]] = (parts[2], int(parts[1], 16))
        elif len(parts) == 3:
            symbols[parts[2]] = (parts[1], 0)
        elif len(parts) == 2:
            symbols[parts[1]] = (parts[0], 0)
    names = demangle(args.prefix + "c++filt", sorted(symbols))

    failures = []
    for name in sorted(symbols):
        for pattern, what in FORBIDDEN:
            if pattern.search(name):
                failures.append(f"forbidden symbol ({what}): {names.get(name, name)}")

    # --- the step path: direct calls and tail calls from the entry ---
    calls = {}
    current = None
    for line in run(args.prefix + "objdump", "-d", "--no-show-raw-insn", args.elf).splitlines():
        header = FUNCTION.match(line)
        if header:
            current = header.group(2)
            calls.setdefault(current, set())
            continue
        branch = BRANCH.match(line)
        if branch and current is not None and branch.group(2) != current:
            calls[current].add(branch.group(2))
    if args.entry not in calls:
        print(f"check_image: {args.elf}: no function {args.entry} in the image", file=sys.stderr)
        return 2
    reachable, todo = set(), [args.entry]
    while todo:
        function = todo.pop()
        if function in reachable:
            continue
        reachable.add(function)
        todo.extend(calls.get(function, ()))

    own, library = {}, {}
    for function in reachable:
        size = symbols.get(function, ("?", 0))[1]
        (library if LIBRARY.match(function) else own)[function] = size
        if DOUBLE_HELPER.match(function):
            failures.append(f"double-precision soft-float helper on the step path: {function}")

    # The step code by unit, from the demangled names; what the compiler inlined into the tick
    # (the control law (15)-(16), the follower, the C API glue) counts as "controller and tick".
    units = {"observer (21)/(22)": 0, "path projection (2)": 0, "attack alarm": 0, "controller and tick": 0}
    for function, size in own.items():
        readable = names.get(function, function)
        if "Observer<" in readable or "all_finite" in readable:
            units["observer (21)/(22)"] += size
        elif "PathTracker<" in readable or "Path<" in readable or "wrap_angle" in readable:
            units["path projection (2)"] += size
        elif "AttackAlarm<" in readable:
            units["attack alarm"] += size
        else:
            units["controller and tick"] += size

    def objects(patterns):
        found = {}
        for name, (kind, size) in symbols.items():
            readable = names.get(name, name)
            if kind.lower() in ("b", "d") and any(p in readable for p in patterns):
                found[readable] = size
        return found

    state = objects(state_patterns)
    reported = objects(report_patterns)
    if not state:
        failures.append(f"no state object matching {state_patterns} in the image")
    step_code = sum(own.values())
    state_bytes = sum(state.values())
    if step_code > args.max_step_code:
        failures.append(f"step code {step_code} B exceeds the budget of {args.max_step_code} B")
    if state_bytes > args.max_state:
        failures.append(f"state {state_bytes} B exceeds the budget of {args.max_state} B")

    sections = run(args.prefix + "size", "-A", args.elf)
    section_sizes = {}
    for line in sections.splitlines():
        parts = line.split()
        if len(parts) >= 2 and parts[0].startswith(".") and parts[1].isdigit():
            section_sizes[parts[0]] = int(parts[1])

    print(f"image {args.elf}: .isr_vector+.text {section_sizes.get('.isr_vector', 0) + section_sizes.get('.text', 0)} B, "
          f".data {section_sizes.get('.data', 0)} B, .bss {section_sizes.get('.bss', 0)} B")
    print(f"step path from {args.entry}: {len(reachable)} functions")
    print(f"  step code (observer + controller + path projection): {step_code} B (budget {args.max_step_code} B)")
    for unit, size in units.items():
        print(f"    {size:6d}  {unit}")
    print("  step code by function:")
    for function, size in sorted(own.items(), key=lambda item: -item[1]):
        print(f"    {size:6d}  {names.get(function, function)}")
    print(f"  C/math library called from the step (not counted): {sum(library.values())} B")
    for function, size in sorted(library.items(), key=lambda item: -item[1]):
        print(f"    {size:6d}  {function}")
    print(f"  state: {state_bytes} B (budget {args.max_state} B)")
    for name, size in sorted(state.items()):
        print(f"    {size:6d}  {name}")
    for name, size in sorted(reported.items()):
        print(f"  also in RAM (not state): {size} B  {name}")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as out:
            json.dump({"step_code_bytes": step_code, "step_code_by_unit": units, "step_code_functions": {names.get(k, k): v for k, v in own.items()},
                       "library_bytes": sum(library.values()), "library_functions": library,
                       "state_bytes": state_bytes, "state_objects": state, "other_objects": reported,
                       "sections": section_sizes, "failures": failures}, out, indent=2)
    if failures:
        for failure in failures:
            print(f"FAIL: {failure}")
        return 1
    print("PASS: no heap, exceptions or RTTI; no double-precision helper on the step path; within budget")
    return 0


if __name__ == "__main__":
    sys.exit(main())
