#!/usr/bin/env python3
"""The host side of the Cortex-M4F replay on qemu-system-arm (examples/cortex_m4/qemu_replay.cpp).

  semihosted_replay.py pack TRAJECTORY.csv PATH.csv open|closed REPLAY.in [--rows K] [--no-truth]
  semihosted_replay.py unpack REPLAY.in REPLAY.out REPLAY.csv --counts-per-instruction R [--ticks TICKS.csv]

pack writes what the image reads by semihosting (little-endian; the layout is qemu_replay.cpp's
header comment): the sizes, the path's waypoints, the initial state and estimate of the run, and per
row t, the recorded state, the recorded measurement and theta (the image takes the measurement
noise of the run as y - C x - Phi theta, as examples/scenario_replay does). --rows keeps the first K
rows (a segment of the run); --no-truth has the image skip the true path error (d is NaN), for an
instruction trace of the ticks (tests/firmware/count_instructions.py).
unpack turns the image's records into the CSV tests/firmware/compare_replay.py reads (the columns
of examples/scenario_replay) and, with --ticks, one row per tick of its instruction count: the
SysTick count of the tick divided by R, the SysTick counts per instruction of the emulation
(-icount shift=S on a board whose SysTick runs at F Hz: R = F * 2^S / 1e9).
Exit 0 written, 2 on unreadable or inconsistent input (one line).
"""
import argparse
import csv
import struct
import sys

MAGIC = 0x31524753  # "SGR1"
HEADER = struct.Struct("<8i")


def fail(message):
    sys.exit(f"semihosted_replay: {message}")


def read_csv(file):
    try:
        with open(file, newline="", encoding="utf-8") as f:
            rows = [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]
    except OSError as error:
        fail(f"{file}: {error.strerror}")
    except ValueError as error:
        fail(f"{file}: expected numbers ({error})")
    if not rows:
        fail(f"{file}: no rows")
    return rows


def count_columns(row, prefix):
    count = 0
    while f"{prefix}{count + 1}" in row:
        count += 1
    return count


def pack(args):
    run, waypoints = read_csv(args.trajectory), read_csv(args.path)
    if args.rows is not None:
        run = run[:args.rows]
    states, outputs, attacks = 3, count_columns(run[0], "y"), count_columns(run[0], "theta")
    try:
        data = [HEADER.pack(MAGIC, states, outputs, attacks, len(waypoints), int(args.closed == "closed"),
                            len(run), int(not args.no_truth))]
        data += [struct.pack("<2d", w["x"], w["y"]) for w in waypoints]
        first = run[0]
        data.append(struct.pack(f"<{2 * states}d", first["x"], first["y"], first["phi"],
                                first["x_hat"], first["y_hat"], first["phi_hat"]))
        for row in run:
            values = [row["t"], row["x"], row["y"], row["phi"]]
            values += [row[f"y{i + 1}"] for i in range(outputs)] + [row[f"theta{i + 1}"] for i in range(attacks)]
            data.append(struct.pack(f"<{len(values)}d", *values))
    except KeyError as error:
        fail(f"missing column {error}")
    with open(args.out, "wb") as out:
        out.write(b"".join(data))


def unpack(args):
    try:
        with open(args.input, "rb") as f:
            magic, states, _, attacks, _, _, rows, _ = HEADER.unpack(f.read(HEADER.size))
        with open(args.output, "rb") as f:
            data = f.read()
    except (OSError, struct.error) as error:
        fail(f"{getattr(error, 'filename', args.input)}: {getattr(error, 'strerror', error)}")
    if magic != MAGIC:
        fail(f"{args.input}: not a replay input")
    record = struct.Struct(f"<{5 + 2 * states + attacks}d4I")
    if len(data) % record.size != 0 or not data:
        fail(f"{args.output}: {len(data)} bytes, not a whole number of {record.size}-byte records")
    names = ["t", "x", "y", "phi", "x_hat", "y_hat", "phi_hat"] + [f"theta{i + 1}_hat" for i in range(attacks)]
    names += ["d", "d_fb", "v", "delta", "alarm"]
    with open(args.csv, "w", newline="", encoding="utf-8") as out, \
            open(args.ticks or "/dev/null", "w", newline="", encoding="utf-8") as ticks:
        writer, tick_writer = csv.writer(out), csv.writer(ticks)
        writer.writerow(names)
        tick_writer.writerow(["t", "instructions", "observer_status", "follower_status"])
        for values in record.iter_unpack(data):
            *numbers, alarm, observer, follower, counts = values
            writer.writerow([repr(v) for v in numbers] + [alarm])
            tick_writer.writerow([repr(numbers[0]), round(counts / args.counts_per_instruction), observer, follower])
    print(f"semihosted_replay: {len(data) // record.size} of {rows} rows replayed by the image")


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    commands = parser.add_subparsers(dest="command", required=True)
    p = commands.add_parser("pack")
    p.add_argument("trajectory")
    p.add_argument("path")
    p.add_argument("closed", choices=["open", "closed"])
    p.add_argument("out")
    p.add_argument("--rows", type=int)
    p.add_argument("--no-truth", action="store_true")
    u = commands.add_parser("unpack")
    u.add_argument("input")
    u.add_argument("output")
    u.add_argument("csv")
    u.add_argument("--counts-per-instruction", type=float, required=True)
    u.add_argument("--ticks")
    args = parser.parse_args()
    (pack if args.command == "pack" else unpack)(args)
    return 0


if __name__ == "__main__":
    sys.exit(main())
