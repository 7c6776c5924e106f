#!/usr/bin/env python3
"""The per-loop table of a soak run (`attslam run --loop N`), from its stats.json, as Markdown.

    attslam run --loop 10 --threads 2 --out OUT          # the built-in flight 10 times, as one flight
    bench/slam/soak_table.py OUT/stats.json

Columns: loop, resident memory at the loop's end (VmRSS) and its peak so far (VmHWM), the keyframes and map
points of the map the loop ends with, the maps made so far (a reset starts a new one), the tracked frames and the
mean tracking time of the loop. The last line compares RSS at the last loop with RSS at loop 2 (the issue's
"RSS at loop 10 <= 1.2x loop 2": loop 1 still holds the first map's growth). Python's standard library only.
"""
import json
import sys


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    with open(sys.argv[1]) as f:
        stats = json.load(f)
    loops = stats.get("loops", [])
    if not loops:
        sys.exit(f"{sys.argv[1]}: no 'loops' (a stats.json of attslam run --loop N)")
    print("| loop | RSS MB | peak RSS MB | keyframes | map points | maps so far | tracked | mean tracking ms |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|")
    for l in loops:
        print(f"| {l['loop'] + 1}{'' if l['complete'] else ' (part)'} | {l['rss_mb']:.1f} | {l['peak_rss_mb']:.1f} | "
              f"{l['map_keyframes']} | {l['map_points']} | {l['maps_so_far']} | {l['tracked_frames']}/{l['frames']} | "
              f"{l['mean_tracking_ms']:.2f} |")
    if len(loops) >= 2:
        ratio = loops[-1]["rss_mb"] / loops[1]["rss_mb"]
        print(f"\nRSS loop {len(loops)} / loop 2 = {ratio:.3f}; resets {stats['resets']}, "
              f"ATE {stats.get('ate', {}).get('rmse_m', float('nan')):.4f} m")


if __name__ == "__main__":
    main()
