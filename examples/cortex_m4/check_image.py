#!/usr/bin/env python3
"""Inspects a linked firmware image (docs/firmware.md, "What CI checks").

  check_image.py firmware.elf --map firmware.map [--entry spoofguard_tick] [--json FILE]

1. No heap, exceptions or RTTI anywhere in the image: no symbol (defined or referenced) of
   malloc/free/sbrk, operator new/delete, the C++ exception ABI, the unwinder, the throw helpers,
   or type_info.
2. The step path: every function reachable by direct calls and tail calls from the tick entry,
   from the disassembly (by address, so aliases such as C1/C2 constructors are one function).
   A reachable function with an indirect branch (blx/bx rN, ldr/mov pc) fails the check: what it
   calls cannot be followed. No reachable function may be a double-precision soft-float helper
   (__aeabi_d*, __*df3, ...), a double-precision libm function (sqrt, floor, __ieee754_sqrt, ...)
   or hold a double-precision instruction (.f64): the Cortex-M4F FPU is single precision.
3. Sizes, attributed by input file from the linker map: the step code is the reachable functions
   from the project's own objects (observer, controller, path projection and the glue), the
   library part is what comes from archives (libm, libc, libgcc) and is reported, not counted.
   The state is the ControlLoop object (--state); every other RAM object of the project's own
   objects is listed (every sized data symbol at a RAM address, weak objects included). The worst-case stack of one tick: the deepest chain of prologue frames
   (push, vpush, sub sp) over the reachable call graph, library functions included.
   Budgets: step code <= --max-step-code, state <= --max-state bytes.
4. No recursion on the step path: no cycle in the reachable call graph (calls and tail calls, a
   function calling itself included), each cycle named by its functions; --no-recursion-from
   FUNCTION extends this check and the indirect-branch check of 2. to what FUNCTION reaches (the
   firmware's start and path loading). The runtime keeps to
   bounded loops and no recursion (docs/firmware.md, "Coding rules"), so its worst-case stack is
   the deepest chain of frames.

Exit 0 when everything holds, 1 when a check fails, 2 on bad usage or a missing tool.
"""
import argparse
import bisect
import json
import re
import shutil
import subprocess
import sys

FORBIDDEN = [
    (re.compile(r"^_?_?(malloc|free|calloc|realloc|memalign|valloc|pvalloc|posix_memalign|aligned_alloc|mallinfo|"
                r"malloc_\w+|_malloc_r|_free_r|_calloc_r|_realloc_r|_memalign_r|_mallinfo_r|__malloc_lock|"
                r"__malloc_unlock|_sbrk|_sbrk_r)$"), "heap"),
    (re.compile(r"^_Zn[wa]"), "operator new"),
    (re.compile(r"^_Zd[la]"), "operator delete"),
    (re.compile(r"^__cxa_"), "C++ exception/runtime ABI"),
    (re.compile(r"^_Unwind_|^__gnu_unwind|^__gnu_Unwind|^__aeabi_unwind_cpp_pr", re.IGNORECASE), "unwinder"),
    (re.compile(r"^__gxx_personality"), "exception personality"),
    (re.compile(r"^_ZT[IS]"), "RTTI (type_info)"),
    (re.compile(r"^_ZSt9terminate|^_ZSt\d+__throw_"), "std::terminate / throw helpers"),
]
# Double-precision helpers of libgcc's soft-float and the ARM EABI run-time.
DOUBLE_HELPER = re.compile(r"^(__aeabi_d\w+|__aeabi_(f|i|ui|l|ul)2d|__(add|sub|mul|div|neg)df3|"
                           r"__(eq|ne|lt|le|gt|ge|un|cmp)df2|__extendsfdf2|__truncdfsf2|__fix(uns)?df[sdt]i|"
                           r"__float(un)?[sdt]idf)$")
# Double-precision libm: the names without the f suffix, and newlib's double kernels.
DOUBLE_LIBM = re.compile(r"^(sin|cos|tan|asin|acos|atan|atan2|sinh|cosh|tanh|exp|exp2|expm1|log|log2|log10|log1p|"
                         r"pow|sqrt|cbrt|hypot|fmod|remainder|floor|ceil|round|trunc|rint|nearbyint|fabs|copysign|"
                         r"scalbn|ldexp|frexp|modf|__ieee754_\w*[^f]|__kernel_\w*[^f])$")
DOUBLE_INSTRUCTION = re.compile(r"\.f64\b|\bvmov\s+r\d+,\s*r\d+,\s*d\d+|\bvmov\s+d\d+,\s*r\d+,\s*r\d+")
INDIRECT = re.compile(r"^\s*[0-9a-f]+:\s+(blx\s+(r\d+|ip|lr)|bx\s+(r\d+|ip)|ldr(\.w)?\s+pc,\s*\[(?!sp\])|mov\s+pc,)")
BRANCH = re.compile(r"^\s*([0-9a-f]+):\s+(bl|blx|b|b\.w|b\.n|b\w\w|b\w\w\.w|b\w\w\.n|cbz|cbnz)\s+(?:r\d+,\s*)?([0-9a-f]+)\s+<")
FUNCTION = re.compile(r"^([0-9a-f]+) <([^>]+)>:$")
INSTRUCTION = re.compile(r"^\s*([0-9a-f]+):\s+(\S+)\s*(.*)$")


def run(tool, *args):
    try:
        return subprocess.run([tool, *args], check=True, capture_output=True, text=True).stdout
    except FileNotFoundError:
        print(f"check_image: {tool}: not found (scripts/install-deps installs gcc-arm-none-eabi)", file=sys.stderr)
        sys.exit(2)
    except subprocess.CalledProcessError as error:
        print(f"check_image: {tool} {' '.join(args)} failed: {error.stderr.strip()}", file=sys.stderr)
        sys.exit(2)


def demangle(tool, names):
    if not names:
        return {}
    out = subprocess.run([tool], input="\n".join(names), capture_output=True, text=True, check=True).stdout
    return dict(zip(names, out.splitlines()))


def map_ranges(map_file):
    """(start, end, input file) of every placed input section of the linker map."""
    try:
        lines = open(map_file, encoding="utf-8", errors="replace").read().splitlines()
    except OSError as error:
        print(f"check_image: {map_file}: {error.strerror}", file=sys.stderr)
        sys.exit(2)
    try:
        lines = lines[lines.index("Linker script and memory map"):]
    except ValueError:
        print(f"check_image: {map_file}: not a GNU ld map (no 'Linker script and memory map')", file=sys.stderr)
        sys.exit(2)
    same_line = re.compile(r"^ \S+\s+0x([0-9a-f]+)\s+0x([0-9a-f]+)\s+(\S.*)$")
    next_line = re.compile(r"^\s+0x([0-9a-f]+)\s+0x([0-9a-f]+)\s+(\S.*)$")
    ranges = []
    previous_was_name = False
    for line in lines:
        match = same_line.match(line) or (next_line.match(line) if previous_was_name else None)
        previous_was_name = bool(re.match(r"^ \.\S+$", line))
        if match:
            start, size = int(match.group(1), 16), int(match.group(2), 16)
            if start and size:
                ranges.append((start, start + size, match.group(3).strip()))
    ranges.sort()
    return ranges


# Cortex-M's SRAM region of the memory map: a data symbol here is a RAM object, whatever its nm
# type (b/d, and v/V for the weak objects of inline variables and template statics).
RAM_REGION = (0x20000000, 0x40000000)


def parse_arguments():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("elf")
    parser.add_argument("--map", required=True, help="the linker map of the image (-Wl,-Map=...)")
    parser.add_argument("--prefix", default="arm-none-eabi-", help="binutils prefix (default arm-none-eabi-)")
    parser.add_argument("--entry", default="spoofguard_tick", help="the tick function (default spoofguard_tick)")
    parser.add_argument("--no-recursion-from", action="append", default=[], metavar="FUNCTION",
                        help="also refuse a cycle of the call graph, or an indirect branch, reachable from "
                             "FUNCTION (repeatable)")
    parser.add_argument("--state", default="g_spoofguard_loop",
                        help="substring of the state object's demangled name (default g_spoofguard_loop)")
    parser.add_argument("--max-step-code", type=int, default=4096)
    parser.add_argument("--max-state", type=int, default=512)
    parser.add_argument("--json", help="also write the figures to this file")
    return parser.parse_args()


def read_symbols(args):
    """name -> (nm type, size, address) of every defined and undefined symbol; the demangled names;
    the size of the function at each address."""
    symbols = {}
    for line in run(args.prefix + "nm", "-S", args.elf).splitlines():
        parts = line.split()
        if len(parts) == 4:
            symbols[parts[3]] = (parts[2], int(parts[1], 16), int(parts[0], 16) & ~1)
        elif len(parts) == 3:
            symbols[parts[2]] = (parts[1], 0, int(parts[0], 16) & ~1)
        elif len(parts) == 2:
            symbols[parts[1]] = (parts[0], 0, None)
    names = demangle(args.prefix + "c++filt", sorted(symbols))
    size_at = {}
    for name, (kind, size, address) in symbols.items():
        if kind.lower() in ("t", "w") and address is not None:
            size_at[address] = max(size_at.get(address, 0), size)
    return symbols, names, size_at


def forbidden_symbols(symbols, names):
    failures = []
    for name in sorted(symbols):
        for pattern, what in FORBIDDEN:
            if pattern.search(name):
                failures.append(f"forbidden symbol ({what}): {names.get(name, name)}")
    return failures


def read_functions(args):
    """address -> {"name", "calls", "lines"} from the disassembly. Only a branch to another
    function's start is a call (or a tail call); a branch into the middle of a function is a local
    jump. A plain branch to its own start is a loop; a call of its own start (bl) is recursion,
    kept as a self-edge."""
    functions = {}
    current = None
    for line in run(args.prefix + "objdump", "-d", "--no-show-raw-insn", args.elf).splitlines():
        header = FUNCTION.match(line)
        if header:
            current = int(header.group(1), 16)
            functions[current] = {"name": header.group(2), "calls": set(), "lines": []}
            continue
        if current is None or not INSTRUCTION.match(line):
            continue
        functions[current]["lines"].append(line)
        branch = BRANCH.match(line)
        if branch:
            target = int(branch.group(3), 16)
            functions[current]["calls"].add(target)
            if branch.group(2) in ("bl", "blx") and target == current:
                functions[current]["calls_itself"] = True
    for address, function in functions.items():
        function["calls"] = {t for t in function["calls"] if t in functions and t != address}
        if function.get("calls_itself"):
            function["calls"].add(address)
    return functions


def function_named(functions, name):
    return next((a for a, f in functions.items() if f["name"] == name), None)


def reachable_from(functions, entry):
    reachable, todo = set(), [entry]
    while todo:
        address = todo.pop()
        if address in reachable:
            continue
        reachable.add(address)
        todo.extend(functions[address]["calls"])
    return reachable


def indirect_branch_failures(functions, addresses, where, names):
    """A function with an indirect branch (blx/bx rN, ldr/mov pc): what it calls cannot be followed."""
    failures = []
    for address in sorted(addresses):
        name = functions[address]["name"]
        line = next((line for line in functions[address]["lines"] if INDIRECT.match(line)), None)
        if line is not None:
            failures.append(f"indirect branch {where} in {names.get(name, name)}: {line.strip()} "
                            "(the call graph cannot be followed through it)")
    return failures


def step_path_failures(functions, reachable, size_at, input_file, names):
    """Splits the step path into the project's functions and the libraries' ({address: size}) and
    checks each function for double precision and a missing size."""
    own, library, failures = {}, {}, []
    for address in reachable:
        function = functions[address]
        name = function["name"]
        size = size_at.get(address, 0)
        from_archive = ".a(" in (input_file(address) or "?")
        (library if from_archive else own)[address] = size
        if not from_archive and size == 0:
            failures.append(f"no size for {names.get(name, name)} on the step path (nm has none): cannot budget it")
        if DOUBLE_HELPER.match(name):
            failures.append(f"double-precision soft-float helper on the step path: {name}")
        if DOUBLE_LIBM.match(name):
            failures.append(f"double-precision libm function on the step path: {name}")
        line = next((line for line in function["lines"] if DOUBLE_INSTRUCTION.search(line)), None)
        if line is not None:
            failures.append(f"double-precision instruction on the step path in {names.get(name, name)}: {line.strip()}")
    return own, library, failures


def start_failures(functions, args, reachable, names):
    """Recursion from the entry and from each --no-recursion-from function (every cycle, named),
    and indirect branches in what only the latter reach. None when a function is missing."""
    failures, seen_cycles, indirect_checked = [], set(), set(reachable)
    for start in [args.entry] + args.no_recursion_from:
        address = function_named(functions, start)
        if address is None:
            print(f"check_image: {args.elf}: no function {start} in the image", file=sys.stderr)
            return None
        where = "on the step path" if start == args.entry else f"reachable from {start}"
        for cycle in call_cycles(functions, address, seen_cycles):
            path = " -> ".join(names.get(functions[a]["name"], functions[a]["name"]) for a in cycle + [cycle[0]])
            failures.append(f"recursion {where} (a cycle in the call graph, no stack bound): {path}")
        if start != args.entry:
            reached = reachable_from(functions, address) - indirect_checked
            failures += indirect_branch_failures(functions, reached, where, names)
            indirect_checked |= reached
    return failures


def frame_bytes(lines):
    """The stack a function's prologue takes: push, vpush, sub sp."""
    total = 0
    for line in lines[:8]:
        match = INSTRUCTION.match(line)
        op, operands = match.group(2), match.group(3)
        registers = re.search(r"\{([^}]*)\}", operands)
        if op in ("push", "push.w") or (op.startswith("stmdb") and operands.startswith("sp!")):
            total += 4 * count_registers(registers.group(1)) if registers else 0
        elif op == "vpush":
            total += 8 * count_registers(registers.group(1)) if registers and "d" in registers.group(1) else \
                4 * count_registers(registers.group(1)) if registers else 0
        elif op in ("sub", "sub.w", "subw") and operands.startswith("sp,"):
            immediate = re.search(r"#(\d+)", operands)
            total += int(immediate.group(1)) if immediate else 0
    return total


def deepest_stack(functions, entry):
    """The deepest chain of prologue frames over the call graph from entry (a cycle, reported as
    recursion, is cut where it closes)."""
    depth_memo = {}

    def deepest(address, trail=()):
        if address in depth_memo:
            return depth_memo[address]
        if address in trail:
            return 0
        below = max((deepest(c, trail + (address,)) for c in functions[address]["calls"]), default=0)
        depth_memo[address] = frame_bytes(functions[address]["lines"]) + below
        return depth_memo[address]

    return deepest(entry)


def ram_objects(symbols, names, input_file, state_pattern):
    """The state objects (names holding state_pattern) and the other RAM objects of the project's
    own objects ({name: size}): every sized data symbol placed in the RAM region, by address."""
    state, project_ram = {}, {}
    for name, (kind, size, address) in symbols.items():
        if kind.lower() in ("t", "w", "a") or address is None or size == 0:
            continue
        if not RAM_REGION[0] <= address < RAM_REGION[1]:
            continue
        readable = names.get(name, name)
        origin = input_file(address) or ""
        if state_pattern in readable:
            state[readable] = size
        elif ".a(" not in origin and origin:
            project_ram[readable] = size
    return state, project_ram


def step_code_by_unit(own, functions, names):
    """The step code by unit, from the demangled names; what the compiler inlined into the tick (the
    control law (15)-(16), the follower, the C API glue) counts as "controller and tick"."""
    units = {"observer (21)/(22)": 0, "path projection (2)": 0, "attack alarm": 0, "controller and tick": 0}
    for address, size in own.items():
        readable = names.get(functions[address]["name"], functions[address]["name"])
        if "Observer<" in readable or "all_finite" in readable:
            units["observer (21)/(22)"] += size
        elif "PathTracker<" in readable or "Path<" in readable or "wrap_angle" in readable:
            units["path projection (2)"] += size
        elif "AttackAlarm<" in readable:
            units["attack alarm"] += size
        else:
            units["controller and tick"] += size
    return units


def section_sizes_of(args):
    sizes = {}
    for line in run(args.prefix + "size", "-A", args.elf).splitlines():
        parts = line.split()
        if len(parts) >= 2 and parts[0].startswith(".") and parts[1].isdigit():
            sizes[parts[0]] = int(parts[1])
    return sizes


def report(args, figures, label, input_file):
    """Prints the figures and, with --json, writes them."""
    sections = figures["sections"]
    print(f"image {args.elf}: .isr_vector+.text {sections.get('.isr_vector', 0) + sections.get('.text', 0)} B, "
          f".data {sections.get('.data', 0)} B, .bss {sections.get('.bss', 0)} B")
    print(f"step path from {args.entry}: {figures['reachable']} functions, worst-case stack {figures['stack']} B")
    print(f"  step code (the project's objects: observer + controller + path projection): {figures['step_code']} B "
          f"(budget {args.max_step_code} B)")
    for unit, size in figures["units"].items():
        print(f"    {size:6d}  {unit}")
    print("  step code by function:")
    for address, size in sorted(figures["own"].items(), key=lambda item: -item[1]):
        print(f"    {size:6d}  {label(address)}")
    print(f"  libraries called from the step (libm, libc, libgcc; not counted): {sum(figures['library'].values())} B")
    for address, size in sorted(figures["library"].items(), key=lambda item: -item[1]):
        print(f"    {size:6d}  {label(address)}  [{(input_file(address) or '?').rsplit('/', 1)[-1]}]")
    print(f"  state: {figures['state_bytes']} B (budget {args.max_state} B)")
    for name, size in sorted(figures["state"].items()):
        print(f"    {size:6d}  {name}")
    print(f"  other RAM of the project's objects: {sum(figures['project_ram'].values())} B")
    for name, size in sorted(figures["project_ram"].items(), key=lambda item: -item[1]):
        print(f"    {size:6d}  {name}")
    if args.json:
        with open(args.json, "w", encoding="utf-8") as out:
            json.dump({"step_code_bytes": figures["step_code"], "step_code_by_unit": figures["units"],
                       "step_code_functions": {label(a): s for a, s in figures["own"].items()},
                       "library_bytes": sum(figures["library"].values()),
                       "library_functions": {label(a): s for a, s in figures["library"].items()},
                       "stack_bytes": figures["stack"], "state_bytes": figures["state_bytes"],
                       "state_objects": figures["state"], "other_ram_objects": figures["project_ram"],
                       "sections": sections, "failures": figures["failures"]},
                      out, indent=2)


def main():
    args = parse_arguments()
    for tool in ("nm", "objdump", "c++filt", "size"):
        if shutil.which(args.prefix + tool) is None:
            print(f"check_image: {args.prefix}{tool}: not found (scripts/install-deps installs gcc-arm-none-eabi)",
                  file=sys.stderr)
            return 2
    ranges = map_ranges(args.map)
    starts = [r[0] for r in ranges]

    def input_file(address):
        i = bisect.bisect_right(starts, address) - 1
        return ranges[i][2] if i >= 0 and ranges[i][0] <= address < ranges[i][1] else None

    symbols, names, size_at = read_symbols(args)
    failures = forbidden_symbols(symbols, names)
    functions = read_functions(args)
    entry = function_named(functions, args.entry)
    if entry is None:
        print(f"check_image: {args.elf}: no function {args.entry} in the image", file=sys.stderr)
        return 2
    reachable = reachable_from(functions, entry)
    own, library, path_failures = step_path_failures(functions, reachable, size_at, input_file, names)
    failures += path_failures
    failures += indirect_branch_failures(functions, reachable, "on the step path", names)
    recursion = start_failures(functions, args, reachable, names)
    if recursion is None:
        return 2
    failures += recursion

    state, project_ram = ram_objects(symbols, names, input_file, args.state)
    if not state:
        failures.append(f"no state object matching {args.state} in the image")
    step_code, state_bytes = sum(own.values()), sum(state.values())
    if step_code > args.max_step_code:
        failures.append(f"step code {step_code} B exceeds the budget of {args.max_step_code} B")
    if state_bytes > args.max_state:
        failures.append(f"state {state_bytes} B exceeds the budget of {args.max_state} B")

    def label(address):
        name = functions[address]["name"]
        return names.get(name, name)

    figures = {"sections": section_sizes_of(args), "reachable": len(reachable), "stack": deepest_stack(functions, entry),
               "step_code": step_code, "units": step_code_by_unit(own, functions, names), "own": own,
               "library": library, "state": state, "state_bytes": state_bytes, "project_ram": project_ram,
               "failures": failures}
    report(args, figures, label, input_file)
    if failures:
        for failure in failures:
            print(f"FAIL: {failure}")
        return 1
    also = f" (nor from {', '.join(args.no_recursion_from)})" if args.no_recursion_from else ""
    print("PASS: no heap, exceptions or RTTI; no double precision, no indirect call and no recursion on the "
          f"step path{also}; within budget")
    return 0


def call_cycles(functions, entry, seen):
    """The cycles of the call graph reachable from entry and not in seen (which gains them), each
    once, found by a depth-first search: a call back to a function on the current call chain
    closes a cycle, listed from the function of the cycle the entry reaches first."""
    cycles, done = [], set()
    chain, on_chain = [], {}
    stack = [(entry, iter(sorted(functions[entry]["calls"])))]
    chain.append(entry)
    on_chain[entry] = 0
    while stack:
        address, callees = stack[-1]
        callee = next(callees, None)
        if callee is None:
            stack.pop()
            chain.pop()
            del on_chain[address]
            done.add(address)
            continue
        if callee in on_chain:
            cycle = chain[on_chain[callee]:]
            lowest = cycle.index(min(cycle))
            key = tuple(cycle[lowest:] + cycle[:lowest])
            if key not in seen:
                seen.add(key)
                cycles.append(cycle)
        elif callee not in done:
            on_chain[callee] = len(chain)
            chain.append(callee)
            stack.append((callee, iter(sorted(functions[callee]["calls"]))))
    return cycles


def count_registers(text):
    count = 0
    for part in text.split(","):
        part = part.strip()
        span = re.match(r"^([a-z]+)(\d+)-[a-z]+(\d+)$", part)
        count += int(span.group(3)) - int(span.group(2)) + 1 if span else (1 if part else 0)
    return count


if __name__ == "__main__":
    sys.exit(main())
