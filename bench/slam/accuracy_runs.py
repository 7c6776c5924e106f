#!/usr/bin/env python3
"""Multi-run accuracy on the independent renderer: catastrophic runs, scale drift and spread, per sequence.

    bench/slam/accuracy_runs.py ATTSLAM OUT [--cache DIR] [--sequences V1_01_easy,...] [--seeds 1,2,3] [--runs 3]
                                [--threads 2] [--render-jobs 2] [--table FILE] [--extra="--realtime --pin"]
                                [--first-run K]
    bench/slam/accuracy_runs.py --combine OUT1/runs.csv OUT2/runs.csv ... [--table FILE]

Renders each EuRoC ground-truth trajectory of ../shared/data/euroc_gt with ../shared/tools/render_euroc_like.py
(fountain-P11 textures tiled as in real buildings, --noise, and --blur on the medium and difficult sequences)
once per seed into the cache (default ~/.cache/attslam/shared_render, outside the repository; a sequence is
rendered again only when its render command changes), runs `ATTSLAM run` on each --runs times into OUT, and
writes a markdown table (stdout, and --table FILE) with, per sequence over its seeds x runs:
  ATE RMSE min / median / max (Sim(3), the main map; "all maps" pools every map, each aligned on its own),
  the worst tracked ratio after initialisation, resets, the worst scale drift (max / min scale of 10 s windows
  with >= 1 m of ground-truth path, eval/scale_drift.h), initialisation time after the camera starts moving
  (the first ground-truth pose 5 cm or 2 degrees from the first), and the catastrophic runs:
  ATE > 0.05 m (easy) or 0.10 m (medium, difficult), drift > 1.3, or tracked < 90 % after initialisation.
A per-run CSV (OUT/runs.csv) holds every figure; --first-run numbers the runs from K, so runs made in batches
(into different OUT folders) can be joined by --combine, which reads runs.csv files and prints their table. Python's standard library only; the renderer needs
python3-numpy and python3-opencv (toolchains/install-deps.sh --shared-tools).
"""
import argparse
import csv
import json
import math
import os
import shlex
import statistics
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
SHARED = os.path.normpath(os.path.join(HERE, "..", "..", "..", "shared"))
SEQUENCES = ["V1_01_easy", "V2_01_easy", "MH_01_easy", "MH_02_easy", "V1_02_medium", "V2_02_medium",
             "MH_04_difficult"]
ATE_BOUND = {"easy": 0.05, "medium": 0.10, "difficult": 0.10}
DRIFT_BOUND = 1.3
TRACKED_BOUND = 0.90


def difficulty(sequence):
    return sequence.rsplit("_", 1)[-1]


def render(sequence, seed, cache, jobs, python):
    """The sequence folder, rendered unless the cache holds it from the same command."""
    out = os.path.join(cache, f"{sequence}_s{seed}")
    cmd = [python, os.path.join(SHARED, "tools", "render_euroc_like.py"),
           "--gt", os.path.join(SHARED, "data", "euroc_gt", f"{sequence}.txt"),
           "--tex-dir", os.path.join(SHARED, "data", "multiview", "fountain-P11", "images"),
           "--out", out, "--seed", str(seed), "--noise"]
    if difficulty(sequence) != "easy":
        cmd.append("--blur")
    stamp = os.path.join(out, "rendered_with.txt")
    # The stamp names the render, not the job count or the folder it went to.
    key = " ".join(shlex.quote(c) for c in cmd[1:] if c != out)
    if os.path.exists(stamp) and open(stamp).read().strip() == key:
        return out
    print(f"rendering {sequence} seed {seed} ...", file=sys.stderr, flush=True)
    r = subprocess.run(cmd + ["--jobs", str(jobs)], stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        sys.exit(f"rendering failed ({r.returncode}): {' '.join(cmd)}\n{r.stderr.strip()[-2000:]}")
    with open(stamp, "w") as f:
        f.write(key + "\n")
    return out


def motion_start_s(gt_tum):
    """Seconds from the first ground-truth pose until the camera has moved 5 cm or turned 2 degrees."""
    rows = [list(map(float, line.split())) for line in open(gt_tum) if line.strip() and not line.startswith("#")]
    t0, p0, q0 = rows[0][0], rows[0][1:4], rows[0][4:8]
    for r in rows:
        moved = math.dist(r[1:4], p0)
        dot = abs(sum(a * b for a, b in zip(r[4:8], q0)))
        turned = math.degrees(2 * math.acos(min(1.0, dot)))
        if moved >= 0.05 or turned >= 2.0:
            return r[0] - t0
    return 0.0


def run(attslam, sequence_dir, out, threads, extra):
    cmd = [attslam, "run", sequence_dir, "--threads", str(threads), "--out", out, *extra]
    r = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed ({r.returncode}):\n{r.stderr.strip()[-2000:]}")
    with open(os.path.join(out, "stats.json")) as f:
        return json.load(f)


def figures(stats, sequence, seed, k, moving_s):
    ate = stats.get("ate", {})
    drift = ate.get("window_scale", {}).get("ratio")
    row = {
        "sequence": sequence, "seed": seed, "run": k,
        "ate_m": ate.get("rmse_m"),
        "ate_all_maps_m": stats.get("ate_all_maps", {}).get("rmse_m"),
        "scale_drift": drift,
        "tracked_after_init": stats["tracked_ratio_after_init"],
        "resets": stats["resets"],
        "maps": stats["maps"],
        "init_frame": stats["initialized_at_frame"],
        "init_after_motion_s": (stats["initialized_at_s"] - moving_s) if stats["initialized_at_frame"] >= 0 else None,
        "keyframes": stats["keyframes"],
        "mean_tracking_ms": stats["tracking_time_ms"]["mean"],
    }
    why = []
    bound = ATE_BOUND[difficulty(sequence)]
    if row["ate_m"] is None or row["ate_m"] > bound:
        why.append(f"ATE {row['ate_m']} > {bound}")
    if drift is None or drift > DRIFT_BOUND:
        why.append(f"drift {drift} > {DRIFT_BOUND}")
    if row["tracked_after_init"] < TRACKED_BOUND:
        why.append(f"tracked {row['tracked_after_init']:.3f} < {TRACKED_BOUND}")
    row["catastrophic"] = "; ".join(why)
    return row


def fmt(v, digits=4):
    return "-" if v is None else f"{v:.{digits}f}"


def table(rows, sequences):
    lines = ["| sequence | runs | ATE min m | ATE median m | ATE max m | ATE all maps max m | worst tracked after init"
             " | resets | worst scale drift | init after motion s (median / max) | catastrophic |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    total = bad = 0
    for s in sequences:
        rs = [r for r in rows if r["sequence"] == s]
        if not rs:
            continue
        ates = [r["ate_m"] for r in rs if r["ate_m"] is not None]
        alls = [r["ate_all_maps_m"] for r in rs if r["ate_all_maps_m"] is not None]
        drifts = [r["scale_drift"] for r in rs if r["scale_drift"] is not None]
        inits = [r["init_after_motion_s"] for r in rs if r["init_after_motion_s"] is not None]
        n_bad = sum(1 for r in rs if r["catastrophic"])
        total += len(rs)
        bad += n_bad
        lines.append(
            f"| {s} | {len(rs)} | {fmt(min(ates) if ates else None)} | {fmt(statistics.median(ates) if ates else None)}"
            f" | {fmt(max(ates) if ates else None)} | {fmt(max(alls) if alls else None)}"
            f" | {min(r['tracked_after_init'] for r in rs) * 100:.1f} % | {sum(r['resets'] for r in rs)}"
            f" | {fmt(max(drifts) if drifts else None, 3)}"
            f" | {fmt(statistics.median(inits) if inits else None, 2)} / {fmt(max(inits) if inits else None, 2)}"
            f" | {n_bad} |")
    lines.append("")
    lines.append(f"{bad} catastrophic of {total} runs (ATE > 0.05 m easy / 0.10 m medium and difficult, scale drift"
                 f" > {DRIFT_BOUND}, or tracked < {TRACKED_BOUND * 100:.0f} % after initialisation).")
    for r in rows:
        if r["catastrophic"]:
            lines.append(f"- {r['sequence']} seed {r['seed']} run {r['run']}: {r['catastrophic']}")
    return "\n".join(lines) + "\n"


def read_runs(path):
    """The rows of a runs.csv, typed as figures() makes them."""
    numbers = {"ate_m", "ate_all_maps_m", "scale_drift", "tracked_after_init", "init_after_motion_s",
               "mean_tracking_ms"}
    integers = {"seed", "run", "resets", "maps", "init_frame", "keyframes"}
    rows = []
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            for k in numbers:
                r[k] = float(r[k]) if r[k] not in ("", "None") else None
            for k in integers:
                r[k] = int(r[k])
            rows.append(r)
    return rows


def main():
    if len(sys.argv) > 1 and sys.argv[1] == "--combine":
        p = argparse.ArgumentParser(description="the table of runs.csv files made in batches")
        p.add_argument("--combine", nargs="+", required=True, metavar="RUNS_CSV")
        p.add_argument("--table", help="also write the markdown table here")
        a = p.parse_args()
        rows = [r for path in a.combine for r in read_runs(path)]
        rows.sort(key=lambda r: (SEQUENCES.index(r["sequence"]) if r["sequence"] in SEQUENCES else 99,
                                 r["seed"], r["run"]))
        sequences = [s for s in SEQUENCES if any(r["sequence"] == s for r in rows)]
        sequences += sorted({r["sequence"] for r in rows} - set(sequences))
        text = table(rows, sequences)
        sys.stdout.write(text)
        if a.table:
            with open(a.table, "w") as f:
                f.write(text)
        return
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("attslam")
    p.add_argument("out")
    p.add_argument("--cache", default=os.path.join(os.path.expanduser("~"), ".cache", "attslam", "shared_render"))
    p.add_argument("--sequences", default=",".join(SEQUENCES))
    p.add_argument("--seeds", default="1,2,3")
    p.add_argument("--runs", type=int, default=3)
    p.add_argument("--first-run", type=int, default=1, help="number of the first run (for runs made in batches)")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--render-jobs", type=int, default=2)
    p.add_argument("--python", default="/usr/bin/python3", help="the python3 with numpy and cv2 for the renderer")
    p.add_argument("--table", help="also write the markdown table here")
    p.add_argument("--extra", default="",
                   help='more `attslam run` options, one string; write --extra="--realtime ..." (with =), since the '
                        "value starts with --")
    a = p.parse_args()
    sequences = [s for s in a.sequences.split(",") if s]
    for s in sequences:
        if s not in ATE_BOUND and difficulty(s) not in ATE_BOUND:
            sys.exit(f"--sequences: {s} is not <name>_easy|medium|difficult")
        if not os.path.exists(os.path.join(SHARED, "data", "euroc_gt", f"{s}.txt")):
            sys.exit(f"--sequences: no ground truth {os.path.join(SHARED, 'data', 'euroc_gt', s + '.txt')}")
    seeds = [int(x) for x in a.seeds.split(",") if x]
    os.makedirs(a.cache, exist_ok=True)
    rows = []
    for s in sequences:
        for seed in seeds:
            folder = render(s, seed, a.cache, a.render_jobs, a.python)
            moving = motion_start_s(os.path.join(folder, "cam_groundtruth_tum.txt"))
            for k in range(a.first_run, a.first_run + a.runs):
                out = os.path.join(a.out, f"{s}_s{seed}", f"run{k}")
                stats = run(a.attslam, folder, out, a.threads, shlex.split(a.extra))
                row = figures(stats, s, seed, k, moving)
                rows.append(row)
                print(f"{s} seed {seed} run {k}: ATE {fmt(row['ate_m'])} m, drift {fmt(row['scale_drift'], 3)}, "
                      f"tracked {row['tracked_after_init'] * 100:.1f} %, resets {row['resets']}, init "
                      f"{fmt(row['init_after_motion_s'], 2)} s after motion {row['catastrophic'] and '  CATASTROPHIC'}",
                      file=sys.stderr, flush=True)
    os.makedirs(a.out, exist_ok=True)
    with open(os.path.join(a.out, "runs.csv"), "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()))
        w.writeheader()
        w.writerows(rows)
    text = table(rows, sequences)
    sys.stdout.write(text)
    if a.table:
        with open(a.table, "w") as f:
            f.write(text)


if __name__ == "__main__":
    main()
