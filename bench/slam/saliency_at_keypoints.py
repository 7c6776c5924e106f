#!/usr/bin/env python3
"""Where a sequence's saliency maps put their weight, seen from the keypoints SLAM would weight.

    bench/slam/saliency_at_keypoints.py SEQUENCE_DIR MAPS_DIR [--every N] [--floor B]

SEQUENCE_DIR is a EuRoC folder (mav0/cam0/data/<t>.png), MAPS_DIR the `attslam saliency` output for it
(<t>.png, 8-bit). On every N-th frame it detects ORB keypoints as ORB-SLAM configures them for EuRoC (OpenCV's ORB:
1000 features, scale 1.2, 8 levels; a stand-in for attslam's own extractor, close enough for where keypoints fall)
and samples the map there. It prints:
  * the histogram of w = (p + b) / 255 at the keypoints (10 bins over [b/255, (255+b)/255]),
  * the mean saliency at keypoints against the map's mean over the whole image (> 1: keypoints sit in salient
    regions, < 1: the salient regions are where there is little texture),
  * the share of the image area with p >= 128, and the map's weighted centroid in image-size units
    (0.5, 0.5 = the centre: a centre-biased map).
Needs python3-numpy and python3-opencv (Debian's python3).
"""
import argparse
import glob
import os
import sys

import cv2
import numpy as np


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("sequence")
    p.add_argument("maps")
    p.add_argument("--every", type=int, default=20)
    p.add_argument("--floor", type=float, default=64.0)
    a = p.parse_args()
    images = sorted(glob.glob(os.path.join(a.sequence, "mav0", "cam0", "data", "*.png")))
    if not images:
        sys.exit(f"{a.sequence}: no mav0/cam0/data/*.png")
    orb = cv2.ORB_create(nfeatures=1000, scaleFactor=1.2, nlevels=8, fastThreshold=20)
    bins = np.linspace(a.floor / 255.0, (255.0 + a.floor) / 255.0, 11)
    hist = np.zeros(10, dtype=np.int64)
    at_keypoints, image_means, salient_area, cx, cy = [], [], [], [], []
    frames = 0
    for path in images[:: a.every]:
        stamp = os.path.splitext(os.path.basename(path))[0]
        map_path = os.path.join(a.maps, stamp + ".png")
        sal = cv2.imread(map_path, cv2.IMREAD_GRAYSCALE)
        if sal is None:
            sys.exit(f"{map_path}: missing or unreadable (the map of frame {stamp})")
        img = cv2.imread(path, cv2.IMREAD_GRAYSCALE)
        if sal.shape != img.shape:
            sys.exit(f"{map_path}: {sal.shape[1]}x{sal.shape[0]}, expected the frame's {img.shape[1]}x{img.shape[0]}")
        keypoints = orb.detect(img, None)
        if not keypoints:
            continue
        xy = np.array([kp.pt for kp in keypoints])
        u = np.clip(np.rint(xy[:, 0]).astype(int), 0, img.shape[1] - 1)
        v = np.clip(np.rint(xy[:, 1]).astype(int), 0, img.shape[0] - 1)
        values = sal[v, u].astype(np.float64)
        hist += np.histogram((values + a.floor) / 255.0, bins=bins)[0]
        at_keypoints.append(values.mean())
        image_means.append(sal.mean())
        salient_area.append((sal >= 128).mean())
        total = sal.sum(dtype=np.float64)
        if total > 0:
            ys, xs = np.mgrid[0 : sal.shape[0], 0 : sal.shape[1]]
            cx.append((xs * sal).sum() / total / sal.shape[1])
            cy.append((ys * sal).sum() / total / sal.shape[0])
        frames += 1
    n = hist.sum()
    print(f"{a.sequence}: {frames} frames (every {a.every}th), {n} keypoints, floor b = {a.floor:g}")
    print("  w histogram (share of keypoints):")
    for i in range(10):
        print(f"    [{bins[i]:.2f}, {bins[i + 1]:.2f})  {100.0 * hist[i] / max(n, 1):5.1f} %")
    ratio = np.mean(at_keypoints) / max(np.mean(image_means), 1e-9)
    print(f"  mean p at keypoints {np.mean(at_keypoints):.1f}, over the image {np.mean(image_means):.1f} "
          f"(ratio {ratio:.2f})")
    print(f"  area with p >= 128: {100.0 * np.mean(salient_area):.1f} %; map centroid "
          f"({np.mean(cx):.2f}, {np.mean(cy):.2f}) of the image size")


if __name__ == "__main__":
    main()
