#!/usr/bin/env python3
"""Compares a scenario replay (examples/scenario_replay) with the spoofguard-sim run it replays.

  compare_replay.py TRAJECTORY.csv REPLAY.csv --estimate-error TOL --heading-error TOL --theta TOL
                    --path-error TOL --path-rmse TOL [--vehicle TOL] [--command TOL] [--label TEXT]

Both are closed loops from the same start under the same attack. What the observer and the
controller do is compared step by step:
  estimate error   |(x^ - x, y^ - y)_replay - (x^ - x, y^ - y)_sim|  (the error the observer makes)
  heading error    |(phi^ - phi)_replay - (phi^ - phi)_sim|
  theta^           |theta^_replay - theta^_sim| per channel (theta is the same in both runs)
  path error       |d_replay - d_sim|, and |rmse_d_replay - rmse_d_sim| over the run
  vehicle, command |(x, y)_replay - (x, y)_sim|, |v|, |delta| differences (default: reported only)
  alarm            every raise and clear at the same step, or within --alarm-steps
The vehicle position itself is not a fair measure between float and double: nothing feeds the
along-track position back, so a speed difference of a few ulps per step accumulates into an
along-track offset that the cross-track error d does not see (docs/firmware.md).
Exit 1 when a deviation exceeds its tolerance or the runs differ in length, 0 otherwise, 2 on
unreadable input.
"""
import argparse
import csv
import math
import sys


def read(file):
    try:
        with open(file, newline="", encoding="utf-8") as f:
            rows = [{k: float(v) for k, v in row.items()} for row in csv.DictReader(f)]
    except OSError as error:
        sys.exit(f"compare_replay: {file}: {error.strerror}")
    except ValueError as error:
        sys.exit(f"compare_replay: {file}: expected numbers ({error})")
    if not rows:
        sys.exit(f"compare_replay: {file}: no rows")
    return rows


def rms(values):
    return math.sqrt(sum(v * v for v in values) / len(values))


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("trajectory")
    parser.add_argument("replay")
    for name in ("estimate-error", "heading-error", "theta", "path-error", "path-rmse"):
        parser.add_argument(f"--{name}", type=float, required=True)
    parser.add_argument("--vehicle", type=float, default=math.inf)
    parser.add_argument("--command", type=float, default=math.inf)
    parser.add_argument("--alarm-steps", type=int, default=0,
                        help="each raise and clear of the alarm within this many steps of the sim's (default 0)")
    parser.add_argument("--label", default="replay")
    args = parser.parse_args()
    sim, replay = read(args.trajectory), read(args.replay)
    try:
        thetas = sorted(k[:-4] for k in replay[0] if k.startswith("theta") and k.endswith("_hat"))
        checks = {
            "estimate error [m]": (args.estimate_error, lambda f, g: math.hypot(
                (g["x_hat"] - g["x"]) - (f["x_hat"] - f["x"]), (g["y_hat"] - g["y"]) - (f["y_hat"] - f["y"]))),
            "heading error [rad]": (args.heading_error, lambda f, g: abs(
                (g["phi_hat"] - g["phi"]) - (f["phi_hat"] - f["phi"]))),
            "theta^ [m]": (args.theta, lambda f, g: max(abs(g[t + "_hat"] - f[t + "_hat"]) for t in thetas)),
            "path error d [m]": (args.path_error, lambda f, g: abs(g["d"] - f["d"])),
            "vehicle position [m]": (args.vehicle, lambda f, g: math.hypot(g["x"] - f["x"], g["y"] - f["y"])),
            "command v [m/s]": (args.command, lambda f, g: abs(g["v"] - f["v"])),
            "command delta [rad]": (args.command, lambda f, g: abs(g["delta"] - f["delta"])),
        }
        worst = {key: (0.0, 0.0) for key in checks}
        for f, g in zip(sim, replay):
            for key, (_, deviation) in checks.items():
                value = deviation(f, g)
                if not value <= worst[key][0]:  # NaN counts as the worst
                    worst[key] = (value, f["t"])
        steps = min(len(sim), len(replay))
        rmse_sim, rmse_replay = rms([r["d"] for r in sim[:steps]]), rms([r["d"] for r in replay[:steps]])
    except KeyError as error:
        sys.exit(f"compare_replay: missing column {error}")

    def transitions(rows):
        out, previous = [], 0.0
        for k, row in enumerate(rows):
            if row["alarm"] != previous:
                out.append((k, row["alarm"]))
                previous = row["alarm"]
        return out

    alarm_sim, alarm_replay = transitions(sim[:steps]), transitions(replay[:steps])
    alarm_ok = len(alarm_sim) == len(alarm_replay) and all(
        a[1] == b[1] and abs(a[0] - b[0]) <= args.alarm_steps for a, b in zip(alarm_sim, alarm_replay))
    alarm_shift = max((abs(a[0] - b[0]) for a, b in zip(alarm_sim, alarm_replay)), default=0)
    failed = len(sim) != len(replay) or not alarm_ok
    print(f"{args.label}: {len(replay)} steps replayed of {len(sim)}")
    for key, (limit, _) in checks.items():
        value, t = worst[key]
        ok = value <= limit
        failed = failed or not ok
        print(f"  {key:22s} max deviation {value:.3e} at t = {t:7.2f} s   tolerance {limit:.1e}  "
              f"{'ok' if ok else 'EXCEEDED'}")
    print(f"  {'alarm':22s} {len(alarm_replay)} raises and clears (sim {len(alarm_sim)}), largest shift "
          f"{alarm_shift} steps   tolerance {args.alarm_steps} steps  {'ok' if alarm_ok else 'EXCEEDED'}")
    rmse_deviation = abs(rmse_replay - rmse_sim)
    ok = rmse_deviation <= args.path_rmse
    failed = failed or not ok
    print(f"  {'rmse_d [m]':22s} {rmse_replay:.6f} (sim {rmse_sim:.6f}): deviation {rmse_deviation:.3e}   "
          f"tolerance {args.path_rmse:.1e}  {'ok' if ok else 'EXCEEDED'}")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
