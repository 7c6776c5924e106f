#!/usr/bin/env python3
"""A/B of mean tracking time between two attslam builds on one sequence, in the same bench run.

    bench/slam/ab_tracking_time.py OLD_BINARY NEW_BINARY SEQUENCE_DIR RUNS [--threads N]
                                   [--old-args="..."] [--new-args="..."]

Runs `attslam run SEQUENCE_DIR --threads N` with each binary RUNS times, alternating which goes first, and
compares the medians of stats.json's tracking_time_ms.mean (total / frames, the paper's mean tracking time).
Prints every run's mean, ATE and keyframe count, then the ratio new / old. --old-args / --new-args add options
to one side's runs ({out} is that run's output folder), so one binary can be compared with itself and an option,
e.g. the cost of the trace: BIN BIN SEQ 8 --new-args="--trace {out}/trace.json". Python's standard library only.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("old")
    p.add_argument("new")
    p.add_argument("sequence")
    p.add_argument("runs", type=int)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--old-args", default="", help="extra `attslam run` options of the old side ({out}: its folder)")
    p.add_argument("--new-args", default="", help="extra `attslam run` options of the new side")
    a = p.parse_args()
    results = {"old": [], "new": []}  # by role: the same binary may be given twice (an A/A check)
    with tempfile.TemporaryDirectory(prefix="attslam_ab_") as tmp:
        for i in range(a.runs):
            for role in ("old", "new") if i % 2 == 0 else ("new", "old"):
                binary = a.old if role == "old" else a.new
                out = os.path.join(tmp, f"run{i}_{role}")
                extra = (a.old_args if role == "old" else a.new_args).replace("{out}", out).split()
                r = subprocess.run([binary, "run", a.sequence, "--threads", str(a.threads), "--out", out] + extra,
                                   stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
                if r.returncode != 0:
                    sys.exit(f"{binary} run {a.sequence} failed ({r.returncode}): {r.stderr.strip()}")
                with open(os.path.join(out, "stats.json")) as f:
                    s = json.load(f)
                results[role].append((s["tracking_time_ms"]["mean"], s.get("ate", {}).get("rmse_m"),
                                        s["keyframes"]))
    for name, binary in (("old", a.old), ("new", a.new)):
        v = results[name]
        extra = a.old_args if name == "old" else a.new_args
        print(f"{name} {binary} {extra}: mean tracking ms {[round(x[0], 3) for x in v]} "
              f"median {statistics.median(x[0] for x in v):.3f}; ATE m {[x[1] for x in v]}; "
              f"keyframes {[x[2] for x in v]}")
    old = statistics.median(x[0] for x in results["old"])
    new = statistics.median(x[0] for x in results["new"])
    print(f"ratio new / old = {new / old:.4f}")


if __name__ == "__main__":
    main()
