#!/usr/bin/env python3
"""What an `attslam compare` folder says about Attention-SLAM against its baseline, beyond compare.md.

    bench/slam/attention_summary.py COMPARE_DIR [--baseline none/off]

Reads COMPARE_DIR/compare.json and every run's stats.json (COMPARE_DIR/runs/<seq>/<source>_<entropy>/run<k>) and
prints, per configuration against the baseline (`none`/`off` unless --baseline says otherwise):
  * ATE pairs: on how many (sequence, run k) pairs the configuration's ATE RMSE is <= the baseline's run k, and on
    how many it tracked at least as many frames (the issue's goal: >= 70 % of the pairs);
  * cost: the ratio of median mean tracking times per sequence (configuration / baseline, same compare run);
  * throughput: frames per second of wall time (the whole pipeline, tracking-thread bound), the saliency stage's
    map time (mean, p99), maps per frame, and the second core's load (mapping + saliency CPU time / wall time).
Python's standard library only.
"""
import argparse
import json
import os
import re
import statistics
import sys


def load_runs(folder):
    with open(os.path.join(folder, "compare.json")) as f:
        table = json.load(f)
    runs = {}
    for r in table["runs"]:
        config = f"{r['source']}/{r['entropy']}"
        stats = None
        source_dir = re.sub(r"[^A-Za-z0-9._-]", "_", r["source"])  # compare_plan.h FolderName
        path = os.path.join(folder, "runs", r["sequence"], f"{source_dir}_{r['entropy']}", f"run{r['run']}",
                            "stats.json")
        if r["ok"] and os.path.exists(path):
            with open(path) as f:
                stats = json.load(f)
        runs[(r["sequence"], config, r["run"])] = (r, stats)
    return table, runs


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("folder")
    p.add_argument("--baseline", default="none/off")
    a = p.parse_args()
    table, runs = load_runs(a.folder)
    sequences = sorted({k[0] for k in runs})
    configs = sorted({k[1] for k in runs})
    if a.baseline not in configs:
        sys.exit(f"{a.folder}: no runs of the baseline {a.baseline} (configurations: {', '.join(configs)})")
    n_runs = table["runs_per_config"]
    print(f"{a.folder}: {len(sequences)} sequences, {n_runs} runs per configuration, baseline {a.baseline}")
    for config in configs:
        pairs = ate_ok = tracked_ok = 0
        worse = []
        cost = []
        fps, map_ms, map_p99, maps_per_frame, load = [], [], [], [], []
        for seq in sequences:
            base_times, times = [], []
            for k in range(n_runs):
                base = runs.get((seq, a.baseline, k), (None, None))
                this = runs.get((seq, config, k), (None, None))
                if this[1] is not None:
                    s = this[1]
                    times.append(s["tracking_time_ms"]["mean"])
                    if s["cpu_s"]["wall"] > 0:
                        fps.append(s["frames"] / s["cpu_s"]["wall"])
                    if "second_core_load" in s["cpu_s"]:
                        load.append(s["cpu_s"]["second_core_load"])
                    stage = s.get("saliency", {}).get("stage")
                    if stage and stage["maps"] > 0:
                        map_ms.append(stage["map_ms"]["mean"])
                        map_p99.append(stage["map_ms"]["p99"])
                        maps_per_frame.append(stage["maps"] / s["frames"])
                if base[1] is not None:
                    base_times.append(base[1]["tracking_time_ms"]["mean"])
                if config == a.baseline or base[1] is None or this[1] is None:
                    continue
                pairs += 1
                b_ate = base[1].get("ate", {}).get("rmse_m", float("inf"))
                t_ate = this[1].get("ate", {}).get("rmse_m", float("inf"))
                if t_ate <= b_ate:
                    ate_ok += 1
                else:
                    worse.append(f"{seq} run {k}: {t_ate:.4f} vs {b_ate:.4f} m")
                if this[1]["tracked_frames"] >= base[1]["tracked_frames"]:
                    tracked_ok += 1
            if times and base_times:
                cost.append((seq, statistics.median(times) / statistics.median(base_times)))
        print(f"\n{config}")
        if config != a.baseline and pairs:
            print(f"  ATE <= baseline on {ate_ok}/{pairs} sequence-run pairs ({100.0 * ate_ok / pairs:.0f} %), "
                  f"tracked frames >= baseline on {tracked_ok}/{pairs}")
            for w in worse:
                print(f"    worse: {w}")
        if cost:
            print("  mean tracking time / baseline: " + ", ".join(f"{s} {c:.3f}x" for s, c in cost))
        if fps:
            print(f"  frames per second (frames / wall): min {min(fps):.1f}, median {statistics.median(fps):.1f}")
        if load:
            print(f"  second core load: median {statistics.median(load):.2f}, max {max(load):.2f}")
        if map_ms:
            print(f"  saliency stage: map time mean {statistics.median(map_ms):.1f} ms (median over runs), "
                  f"p99 {max(map_p99):.1f} ms (max over runs), maps per frame {statistics.median(maps_per_frame):.2f}")


if __name__ == "__main__":
    main()
