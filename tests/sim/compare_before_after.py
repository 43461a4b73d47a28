#!/usr/bin/env python3
"""Runs two builds of spoofguard-sim on every shipped scenario and on campaigns, and tables their
metrics side by side (docs/robustness.md, "Causal odometry: what changed").

  compare_before_after.py BEFORE_TREE AFTER_TREE OUT_DIR [--campaign NAME ...]

A tree is a source checkout with a release build (TREE/build/release/bin/spoofguard-sim); each
build runs its own tree's scenario and campaign files (models/scenarios/*.toml, every one the
AFTER tree ships; models/campaigns/NAME.toml, default: default and odometry). Scenarios that name
no gains record run with --compiled-gains. Compared: metrics.json without the wall times
(sim_wall_s, mean_step_ns) and the bytes of trajectory.csv; summary.json without the identity of
the inputs (the tool's version differs by design) and the bytes of runs.csv. Prints a markdown
table; exit 0 when every compared value is equal, 1 when one differs, 2 on a failed run.
"""
import argparse
import hashlib
import json
import pathlib
import subprocess
import sys

WALL_TIMES = {"sim_wall_s", "mean_step_ns"}


def sim(tree, args):
    exe = pathlib.Path(tree) / "build" / "release" / "bin" / "spoofguard-sim"
    done = subprocess.run([str(exe), *args], capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"compare_before_after: {exe} {' '.join(args)}: exit {done.returncode}: {done.stderr.strip()}")


def digest(file):
    return hashlib.sha256(pathlib.Path(file).read_bytes()).hexdigest()[:12]


def without_identity(summary):
    """summary.json minus what names the inputs and the tool (hashes, version)."""
    if isinstance(summary, dict):
        return {k: without_identity(v) for k, v in summary.items()
                if k not in ("identity", "inputs", "campaign_sha256", "tool")}
    if isinstance(summary, list):
        return [without_identity(v) for v in summary]
    return summary


def flatten(value, prefix=""):
    if isinstance(value, dict):
        for k, v in value.items():
            yield from flatten(v, f"{prefix}.{k}" if prefix else k)
    elif isinstance(value, list):
        for i, v in enumerate(value):
            yield from flatten(v, f"{prefix}[{i}]")
    else:
        yield prefix, value


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("before")
    parser.add_argument("after")
    parser.add_argument("out")
    parser.add_argument("--campaign", action="append", help="campaign name (default: default, odometry)")
    args = parser.parse_args()
    out = pathlib.Path(args.out)
    differs = False
    rows = []

    for scenario in sorted((pathlib.Path(args.after) / "models" / "scenarios").glob("*.toml")):
        name = scenario.stem
        compiled = "gains" not in {line.split("=")[0].strip() for line in scenario.read_text().splitlines()}
        metrics, csv = {}, {}
        for label, tree in (("before", args.before), ("after", args.after)):
            run = out / label / name
            extra = ["--compiled-gains"] if compiled else []
            sim(tree, [str(pathlib.Path(tree) / "models" / "scenarios" / scenario.name), *extra, "--out", str(run),
                       "--no-figures", "--quiet"])
            metrics[label] = {k: v for k, v in json.loads((run / "metrics.json").read_text()).items() if k not in WALL_TIMES}
            csv[label] = digest(run / "trajectory.csv")
        for key in metrics["after"]:
            a, b = metrics["before"].get(key), metrics["after"][key]
            if key in ("rmse_d", "rmse_theta1", "rmse_theta2", "alarm_delay_s", "false_alarm_steps") or a != b:
                rows.append((name, key, a, b))
            differs = differs or a != b
        rows.append((name, "trajectory.csv sha256", csv["before"], csv["after"]))
        differs = differs or csv["before"] != csv["after"]

    for campaign in args.campaign or ["default", "odometry"]:
        summaries, runs = {}, {}
        for label, tree in (("before", args.before), ("after", args.after)):
            run = out / label / f"campaign_{campaign}"
            sim(tree, ["--campaign", str(pathlib.Path(tree) / "models" / "campaigns" / f"{campaign}.toml"), "--out", str(run),
                       "--no-figures", "--quiet"])
            summaries[label] = dict(flatten(without_identity(json.loads((run / "summary.json").read_text()))))
            runs[label] = digest(run / "runs.csv")
        keys = [k for k in summaries["after"] if k.startswith("all.")] or list(summaries["after"])
        for key in summaries["after"]:
            a, b = summaries["before"].get(key), summaries["after"][key]
            if a != b or key in keys[:12]:
                rows.append((f"campaign {campaign}", key, a, b))
            differs = differs or a != b
        rows.append((f"campaign {campaign}", "runs.csv sha256", runs["before"], runs["after"]))
        differs = differs or runs["before"] != runs["after"]

    print("| run | value | before | after |\n|---|---|---|---|")
    for run, key, a, b in rows:
        mark = "" if a == b else " **differs**"
        print(f"| {run} | {key} | {a} | {b}{mark} |")
    print("\nevery compared value equal" if not differs else "\nsome values differ (marked)")
    return 1 if differs else 0


if __name__ == "__main__":
    sys.exit(main())
