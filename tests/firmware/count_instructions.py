#!/usr/bin/env python3
"""The instructions and an estimate of the cycles of each tick, from an instruction trace of the
Cortex-M4F replay image (examples/cortex_m4/qemu_replay.cpp) under qemu-system-arm.

  count_instructions.py IMAGE.elf TRACE.log --icount-ticks TICKS.csv [--clock-hz F] [--json FILE]

TRACE.log is `qemu-system-arm ... -singlestep -d exec,nochain -D TRACE.log`: one line per executed
instruction, its address the second field of the bracket. A tick is what executes from one read
of SysTick in spoofguard_replay_systick_now to the next (the window the image times), so the count
here and the image's own SysTick count under -icount (TICKS.csv, semihosted_replay.py unpack) are
two routes to the same number: they must agree exactly, tick by tick, for the ticks traced.

The cycles are estimated from the instructions the trace shows executed, each weighted by its
timing in the Cortex-M4 Technical Reference Manual (ARM DDI 0439, "Processor instruction timings"
and "FPU instruction set" tables), and given as a range:
  lower: a taken branch, call or return costs 1 + P with pipeline refill P = 1; loads, stores 1 or
         2 as listed; no flash wait state (code in the ART cache or in RAM);
  upper: P = 3, loads and stores 2 (none pipelined), an integer divide 12, and 5 flash wait states
         (the STM32F4 at 168 MHz) added to every taken branch, to every load (the gains are read
         from flash through a pointer, so any load may be a flash load) and to every sequential
         fetch of a new 128-bit flash line (an instruction reached without a taken branch whose
         bytes start a line, or cross into one, the previous instruction did not touch): the
         flash with no ART accelerator, prefetch or cache at all.
The upper figure is a per-tick estimate of the traced ticks only. The worst tick of the whole run
is estimated, not bounded: the most instructions of any tick of the -icount run (all of TICKS.csv)
times the largest upper cycles per instruction of the traced ticks (an untraced tick could have a
higher ratio, e.g. one taking sinf's large-argument reduction), and set against the cycle budgets
of a --clock-hz core (default 168 MHz) at 100 Hz and 1 kHz.
Exit 0 when the two instruction counts agree and the worst tick fits the 1 kHz budget, 1 when not,
2 on unreadable input.
"""
import argparse
import csv
import json
import re
import subprocess
import sys

CONDITION = r"(?:eq|ne|cs|cc|hs|lo|mi|pl|vs|vc|hi|ls|ge|lt|gt|le|al)"
FLASH_WAIT_STATES = 5  # STM32F4 at 168 MHz, 3.3 V (reference manual RM0090, flash access latency)


def fail(message, status=2):
    print(f"count_instructions: {message}", file=sys.stderr)
    sys.exit(status)


def disassemble(elf):
    """address -> (mnemonic without width or condition, operands, size in bytes)."""
    try:
        text = subprocess.run(["arm-none-eabi-objdump", "-d", "--no-show-raw-insn", elf], check=True,
                              capture_output=True, text=True).stdout
    except (OSError, subprocess.CalledProcessError) as error:
        fail(f"arm-none-eabi-objdump -d {elf}: {error}")
    lines = [re.match(r"^\s*([0-9a-f]+):\s+(\S+)\s*(.*)$", line) for line in text.splitlines()]
    lines = [(int(m.group(1), 16), m.group(2), m.group(3)) for m in lines if m]
    instructions = {}
    for (address, mnemonic, operands), following in zip(lines, lines[1:] + [(None, None, None)]):
        size = (following[0] - address) if following[0] is not None else 4
        instructions[address] = (mnemonic, operands, size)
    read = next((a for a, (m, o, _) in sorted(instructions.items()) if m.startswith("ldr") and "#24]" in o
                 and a in function_range(text, "spoofguard_replay_systick_now")), None)
    if read is None:
        fail(f"{elf}: no SysTick read (ldr ... #24]) in spoofguard_replay_systick_now")
    return instructions, read


def function_range(text, name):
    match = re.search(rf"^([0-9a-f]+) <{name}>:\n((?:\s+[0-9a-f]+:.*\n)+)", text, re.MULTILINE)
    if not match:
        fail(f"no function {name} in the image")
    addresses = [int(line.split(":")[0], 16) for line in match.group(2).splitlines()]
    return range(addresses[0], addresses[-1] + 1)


# The operations the weights below name, and the single-cycle data-processing ones; a mnemonic
# is one of these, optionally with the flag-setting s, a condition code (inside an IT block, or
# a conditional branch b<cond>) and a width or data-type suffix.
OPERATIONS = {"b", "bl", "blx", "bx", "cbz", "cbnz", "pop", "push", "ldm", "ldmia", "ldmdb", "stm", "stmia",
              "stmdb", "ldr", "ldrb", "ldrh", "ldrsb", "ldrsh", "ldrd", "str", "strb", "strh", "strd", "sdiv",
              "udiv", "mul", "mla", "mls", "umull", "smull", "umlal", "smlal", "it", "nop", "mov", "movw", "movt",
              "mvn", "add", "addw", "adc", "sub", "subw", "sbc", "rsb", "neg", "cmp", "cmn", "tst", "teq", "and",
              "orr", "orn", "eor", "bic", "lsl", "lsr", "asr", "ror", "rrx", "ubfx", "sbfx", "bfi", "bfc", "uxtb",
              "uxth", "sxtb", "sxth", "clz", "rev", "rbit", "sel", "uadd8", "usat", "ssat", "pld", "dsb", "isb",
              "dmb", "bkpt", "vldr", "vstr", "vldmia", "vldmdb", "vstmia", "vstmdb", "vpush", "vpop", "vmov",
              "vmrs", "vmsr", "vadd", "vsub", "vmul", "vnmul", "vdiv", "vsqrt", "vabs", "vneg", "vcmp", "vcmpe",
              "vcvt", "vmla", "vmls", "vnmla", "vnmls", "vfma", "vfms", "vfnma", "vfnms"}


def base(mnemonic):
    """The operation of a mnemonic: no width or data type, no s, no condition code."""
    op = mnemonic.split(".")[0]
    if op.startswith("it"):
        return "it"
    if re.fullmatch(rf"b{CONDITION}", op):  # bls is b + ls, not bl + s
        return "b"
    for candidate in (op, op[:-2] if re.fullmatch(rf"\w+{CONDITION}", op) else None):
        if candidate in OPERATIONS:
            return candidate
        if candidate and candidate.endswith("s") and candidate[:-1] in OPERATIONS:
            return candidate[:-1]
    return op


def registers(operands):
    group = re.search(r"\{([^}]*)\}", operands)
    if not group:
        return 1
    count = 0
    for part in group.group(1).split(","):
        span = re.match(r"^\s*[a-z]+(\d+)-[a-z]+(\d+)\s*$", part)
        count += int(span.group(2)) - int(span.group(1)) + 1 if span else 1
    return count


def cycles(mnemonic, operands, taken):
    """(lower, upper) cycles of one executed instruction."""
    op = base(mnemonic)
    refill = (1, 3)
    wait = FLASH_WAIT_STATES
    if op in ("b", "bl", "blx", "bx", "cbz", "cbnz"):
        return (1 + refill[0], 1 + refill[1] + wait) if taken else (1, 1)
    if op in ("pop", "ldmia", "ldm", "ldmdb", "ldmfd"):
        n = registers(operands)
        return (1 + n + refill[0], 1 + n + refill[1] + 2 * wait) if "pc" in operands else (1 + n, 1 + n + wait)
    if op in ("vpop", "vldmia", "vldmdb"):
        return (1 + registers(operands), 1 + registers(operands) + wait)
    if op in ("push", "stmdb", "stmia", "stm", "stmfd", "vpush", "vstmia", "vstmdb"):
        return (1 + registers(operands),) * 2
    if op == "strd":
        return (3, 3)
    if op == "ldrd":
        return (3, 3 + wait)
    if op.startswith("ldr") or op == "vldr":
        return (2 if op == "vldr" else 1, 2 + wait)
    if op.startswith("str") or op == "vstr":
        return (1, 2)
    if op in ("sdiv", "udiv"):
        return (2, 12)
    if op in ("mla", "mls"):
        return (2, 2)
    if op in ("vdiv", "vsqrt"):
        return (14, 14)
    if op in ("vmla", "vmls", "vnmla", "vnmls", "vfma", "vfms", "vfnma", "vfnms"):
        return (3, 3)
    if op == "vmov" and operands.count(",") == 2:  # two core registers to or from the FPU
        return (2, 2)
    if op == "it":
        return (0, 1)
    return (1, 1)


def trace_addresses(trace):
    pattern = re.compile(r"^Trace \d+: \S+ \[[0-9a-f]+/([0-9a-f]+)/")
    try:
        with open(trace, encoding="utf-8", errors="replace") as f:
            for line in f:
                match = pattern.match(line)
                if match:
                    yield int(match.group(1), 16)
    except OSError as error:
        fail(f"{trace}: {error.strerror}")


FLASH_LINE_BYTES = 16  # the STM32F4 flash reads 128 bits at a time


def fetch_stall(previous, previous_size, address, size, taken):
    """Wait states (upper estimate) of fetching the instruction at address, size bytes, after the
    one at previous: one flash access per 128-bit line it touches that the previous instruction
    did not (sequential), or beyond its first line (after a taken branch, whose refill already
    pays for the first line)."""
    first, last = address // FLASH_LINE_BYTES, (address + size - 1) // FLASH_LINE_BYTES
    if taken:
        return (last - first) * FLASH_WAIT_STATES
    previous_last = (previous + previous_size - 1) // FLASH_LINE_BYTES
    return max(0, last - max(first - 1, previous_last)) * FLASH_WAIT_STATES


def ticks_from_trace(instructions, read, addresses):
    """[(instructions, lower cycles, upper cycles)] of each window between two SysTick reads, from
    the executed addresses in order; an instruction's branch was taken when the next address is
    not the one after it. The upper figure includes the flash line fetch of the next instruction."""
    ticks, window, previous, inside = [], None, None, False
    for address in addresses:
        if previous is not None and window is not None:
            mnemonic, operands, size = instructions.get(previous, ("?", "", 2))
            taken = address != previous + size
            low, high = cycles(mnemonic, operands, taken)
            high += fetch_stall(previous, size, address, instructions.get(address, ("?", "", 2))[2], taken)
            window[0] += 1
            window[1] += low
            window[2] += high
        if address == read:
            if inside:
                ticks.append(tuple(window))
                window = None
            else:
                window = [0, 0, 0]
            inside = not inside
        previous = address
    return ticks


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("elf")
    parser.add_argument("trace")
    parser.add_argument("--icount-ticks", required=True, help="TICKS.csv of the -icount run")
    parser.add_argument("--clock-hz", type=float, default=168e6)
    parser.add_argument("--json")
    args = parser.parse_args()
    instructions, read = disassemble(args.elf)
    traced = ticks_from_trace(instructions, read, trace_addresses(args.trace))
    if not traced:
        fail(f"{args.trace}: no tick between two SysTick reads")
    try:
        with open(args.icount_ticks, newline="", encoding="utf-8") as f:
            timed = [int(row["instructions"]) for row in csv.DictReader(f)]
    except (OSError, KeyError, ValueError) as error:
        fail(f"{args.icount_ticks}: {error}")
    mismatches = [(k, t[0], timed[k]) for k, t in enumerate(traced) if k >= len(timed) or t[0] != timed[k]]
    cpi_low = max(t[1] / t[0] for t in traced)
    cpi_high = max(t[2] / t[0] for t in traced)
    print(f"count_instructions: {len(traced)} ticks traced; instructions per tick "
          f"{min(t[0] for t in traced)} .. {max(t[0] for t in traced)} (the -icount SysTick count: "
          f"{'the same for every tick' if not mismatches else f'{len(mismatches)} ticks differ'})")
    print(f"  cycles per instruction: {min(t[1] / t[0] for t in traced):.3f} .. {cpi_low:.3f} (lower), "
          f"{min(t[2] / t[0] for t in traced):.3f} .. {cpi_high:.3f} (upper)")
    for k, (count, low, high) in enumerate(traced[:3]):
        print(f"  tick {k}: {count} instructions, {low} .. {high} cycles")
    worst = max(timed)
    mean = sum(timed) / len(timed)
    worst_cycles = worst * cpi_high
    budgets = {rate: args.clock_hz / rate for rate in (100, 1000)}
    after_first = max(timed[1:], default=0)
    print(f"  the -icount run: {len(timed)} ticks, instructions per tick mean {mean:.0f}, most {worst} "
          f"(tick {timed.index(worst)}); after the first tick at most {after_first}")
    print(f"  worst tick estimated at {worst_cycles:.0f} cycles (its instructions x the largest traced upper "
          f"cycles per instruction, not a bound) = {worst_cycles / args.clock_hz * 1e6:.0f} us at "
          f"{args.clock_hz / 1e6:.0f} MHz: " + ", ".join(
              f"{100 * worst_cycles / budget:.2f} % of the {rate} Hz budget ({budget:.0f} cycles)"
              for rate, budget in budgets.items()))
    if args.json:
        with open(args.json, "w", encoding="utf-8") as out:
            json.dump({"icount_ticks": len(timed), "instructions_mean": mean, "instructions_max": worst,
                       "instructions_max_after_first_tick": after_first,
                       "worst_tick_cycles_upper": worst_cycles, "ticks": [{"instructions": c, "cycles_lower": lo, "cycles_upper": hi} for c, lo, hi in traced],
                       "cpi_lower_max": cpi_low, "cpi_upper_max": cpi_high, "mismatches": mismatches}, out, indent=2)
    for k, by_trace, by_timer in mismatches[:5]:
        print(f"FAIL: tick {k}: {by_trace} instructions by trace, {by_timer} by the -icount SysTick count")
    over = worst_cycles > budgets[1000]
    if over:
        print(f"FAIL: the worst tick, {worst_cycles:.0f} cycles, exceeds the 1 kHz budget of {budgets[1000]:.0f}")
    return 1 if mismatches or over else 0


if __name__ == "__main__":
    sys.exit(main())
