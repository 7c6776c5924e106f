#!/usr/bin/env python3
"""The tail of per-frame tracking time: median, p90, p99 and max per sequence, whole run and tracked frames.

    bench/slam/latency_tail.py ATTSLAM_BINARY SEQUENCE_DIR... [--runs N] [--threads 2] [--args="..."]
                               [--compare-args="..."]

Runs `attslam run SEQUENCE_DIR --threads N [--args]` RUNS times per sequence and reads frames.csv's total_ms (the
whole Track call: the frame's time on the tracking thread). "all" is every frame, initialisation included, which
is what a robot waiting for a pose sees; "tracked" is the frames tracked against the map. The figures are the
median over runs of each statistic; p99/median is the issue's flatness ratio (<= 2 wanted, and max <= 25 ms).
With --compare-args, a second configuration runs alternately in the same bench run (e.g. --args="--pin"
against none) and gets its own rows. Python's standard library only.
"""
import argparse
import csv
import os
import statistics
import subprocess
import sys
import tempfile


def percentile(sorted_values, q):
    # Nearest rank (stats.json interpolates between ranks; at a thousand frames and more the two differ little).
    if not sorted_values:
        return float("nan")
    k = min(len(sorted_values) - 1, max(0, int(round(q * (len(sorted_values) - 1)))))
    return sorted_values[k]


def summarise(values):
    v = sorted(values)
    return {"median": percentile(v, 0.5), "p90": percentile(v, 0.9), "p99": percentile(v, 0.99),
            "max": v[-1] if v else float("nan"), "n": len(v)}


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("binary")
    p.add_argument("sequences", nargs="+")
    p.add_argument("--runs", type=int, default=3)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--args", default="", help="extra `attslam run` options")
    p.add_argument("--compare-args", default=None, help="a second configuration's options, run alternately")
    a = p.parse_args()
    configs = [a.args] + ([a.compare_args] if a.compare_args is not None else [])
    rows = []
    with tempfile.TemporaryDirectory(prefix="attslam_tail_") as tmp:
        for seq in a.sequences:
            per_config = {c: {"all": [], "tracked": []} for c in configs}
            for i in range(a.runs):
                order = configs if i % 2 == 0 else configs[::-1]
                for c in order:
                    out = os.path.join(tmp, f"{os.path.basename(seq.rstrip('/'))}_{configs.index(c)}_{i}")
                    cmd = [a.binary, "run", seq, "--threads", str(a.threads), "--out", out] + c.split()
                    r = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
                    if r.returncode != 0:
                        sys.exit(f"{' '.join(cmd)} failed ({r.returncode}): {r.stderr.strip()}")
                    with open(os.path.join(out, "frames.csv")) as f:
                        frames = list(csv.DictReader(f))
                    per_config[c]["all"].append(summarise([float(x["total_ms"]) for x in frames]))
                    per_config[c]["tracked"].append(summarise(
                        [float(x["total_ms"]) for x in frames if x["tracked"] == "1" and x["method"] != "init"]))
            for c in configs:
                for part in ("all", "tracked"):
                    runs = per_config[c][part]
                    med = {k: statistics.median(r[k] for r in runs) for k in ("median", "p90", "p99", "max")}
                    rows.append((os.path.basename(seq.rstrip("/")), c or "(none)", part, med,
                                 [round(r["max"], 1) for r in runs], runs[0]["n"]))
    print(f"| sequence | options | frames | n | median ms | p90 | p99 | max | p99 / median | max per run |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for seq, c, part, m, maxes, n in rows:
        print(f"| {seq} | {c} | {part} | {n} | {m['median']:.2f} | {m['p90']:.2f} | {m['p99']:.2f} | {m['max']:.1f} | "
              f"{m['p99'] / m['median']:.2f} | {maxes} |")


if __name__ == "__main__":
    main()
