#!/usr/bin/env python3
"""The saliency floor b of w = (p + b) / 255, chosen by measurement: ATE of Attention-SLAM for several b.

    bench/slam/floor_sweep.py ATTSLAM OUT SEQUENCE_DIR... [--floors 0,16,32,64,128,255] [--runs 3] [--threads 2]
                              [--source salnavnet]

Runs `ATTSLAM compare SEQUENCES --sources none` once (the baseline) and `--sources SOURCE --saliency-floor b` for
each b, into OUT/baseline and OUT/b<b>, then prints per b: the median ATE RMSE per sequence, the mean over the
sequences of (median ATE / baseline median ATE), and on how many sequence-run pairs the ATE is <= the baseline's
run of the same index. The smallest mean ratio is the floor the data favours. Python's standard library only.
"""
import argparse
import json
import os
import statistics
import subprocess
import sys


def compare(attslam, out, sequences, args):
    cmd = [attslam, "compare", *sequences, "--out", out, *args]
    r = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed ({r.returncode}):\n{r.stderr.strip()}")
    with open(os.path.join(out, "compare.json")) as f:
        return json.load(f)


def ate_by_run(table):
    runs = {}
    for r in table["runs"]:
        if r["ok"] and r.get("ate_rmse_m") is not None:
            runs[(r["sequence"], r["run"])] = r["ate_rmse_m"]
    return runs


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("attslam")
    p.add_argument("out")
    p.add_argument("sequences", nargs="+")
    p.add_argument("--floors", default="0,16,32,64,128,255")
    p.add_argument("--runs", type=int, default=3)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--source", default="salnavnet")
    a = p.parse_args()
    common = ["--runs", str(a.runs), "--threads", str(a.threads)]
    base = ate_by_run(compare(a.attslam, os.path.join(a.out, "baseline"), a.sequences, common + ["--sources", "none"]))
    sequences = sorted({s for s, _ in base})

    def median_of(runs, seq):
        values = [v for (s, _), v in runs.items() if s == seq]
        return statistics.median(values) if values else float("nan")

    print("b     " + "  ".join(f"{s[:14]:>14}" for s in sequences) + "  ATE/base  pairs<=base")
    print("none  " + "  ".join(f"{median_of(base, s):14.4f}" for s in sequences))
    for b in a.floors.split(","):
        runs = ate_by_run(compare(a.attslam, os.path.join(a.out, f"b{b}"), a.sequences,
                                  common + ["--sources", a.source, "--saliency-floor", b]))
        ratios = [median_of(runs, s) / median_of(base, s) for s in sequences]
        pairs = [(k, v) for k, v in runs.items() if k in base]
        better = sum(1 for k, v in pairs if v <= base[k])
        print(f"{b:<5} " + "  ".join(f"{median_of(runs, s):14.4f}" for s in sequences) +
              f"  {statistics.mean(ratios):8.3f}  {better}/{len(pairs)}")


if __name__ == "__main__":
    main()
