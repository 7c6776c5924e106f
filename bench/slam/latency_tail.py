#!/usr/bin/env python3
"""The tail of per-frame tracking time: median, p90, p99 and max per sequence, whole run and tracked frames.

    bench/slam/latency_tail.py ATTSLAM_BINARY SEQUENCE_DIR... [--runs N] [--threads 2] [--args="..."]
                               [--compare-args="..."] [--baseline FILE [--baseline-label NAME]]

Runs `attslam run SEQUENCE_DIR --threads N [--args]` RUNS times per sequence and reads frames.csv's total_ms (the
whole Track call: the frame's time on the tracking thread). "all" is every frame, initialisation included, which
is what a robot waiting for a pose sees; "tracked" is the frames tracked against the map. The figures are the
median over runs of each statistic; p99/median is the issue's flatness ratio (<= 2 wanted, and max <= 25 ms).
With --compare-args, a second configuration runs alternately in the same bench run (e.g. --args="--pin"
against none) and gets its own rows.

--baseline FILE puts another system's per-frame tracking times beside ours (ORB-SLAM2's, by default labelled so):
a CSV with a header and the columns `sequence` (the sequence folder's name, as in the table) and `tracking_ms`
(one row per frame, every frame, in any order; several runs of a sequence may simply be concatenated, and are
then pooled). ORB-SLAM2's mono_euroc keeps these times in vTimesTrack (seconds) and prints only their median and
mean; writing each element times 1000 as a row is a two-line patch there. A sequence of ours that the file does
not name gets no baseline row; a file without the two columns, or with a value that is not a number, is an error
naming the file and line. Python's standard library only.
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


def read_baseline(path):
    """{sequence: [ms, ...]} from a --baseline CSV (see the top of this file)."""
    times = {}
    try:
        with open(path, newline="") as f:
            reader = csv.DictReader(f)
            missing = {"sequence", "tracking_ms"} - set(reader.fieldnames or [])
            if missing:
                sys.exit(f"{path}:1: expected the columns sequence and tracking_ms, missing {', '.join(sorted(missing))}")
            for row in reader:
                try:
                    ms = float(row["tracking_ms"])
                except (TypeError, ValueError):
                    sys.exit(f"{path}:{reader.line_num}: tracking_ms: expected a number, got {row['tracking_ms']!r}")
                if not ms >= 0:
                    sys.exit(f"{path}:{reader.line_num}: tracking_ms: expected >= 0, got {ms}")
                times.setdefault(row["sequence"], []).append(ms)
    except OSError as e:
        sys.exit(f"cannot read the baseline file {path}: {e.strerror}")
    return times


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("binary")
    p.add_argument("sequences", nargs="+")
    p.add_argument("--runs", type=int, default=3)
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--args", default="", help="extra `attslam run` options")
    p.add_argument("--compare-args", default=None, help="a second configuration's options, run alternately")
    p.add_argument("--baseline", default=None, help="CSV of another system's per-frame times (sequence,tracking_ms)")
    p.add_argument("--baseline-label", default="ORB-SLAM2", help="its name in the table")
    a = p.parse_args()
    baseline = read_baseline(a.baseline) if a.baseline else {}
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
            name = os.path.basename(seq.rstrip("/"))
            if name in baseline:  # one pooled distribution: its figures are those of all its frames
                b = summarise(baseline[name])
                rows.append((name, f"{a.baseline_label} (--baseline)", "all", b, [round(b["max"], 1)], b["n"]))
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
