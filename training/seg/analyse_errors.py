#!/usr/bin/env python3
"""Where a road model's errors lie on an exported dataset: per frame, the misclassified pixels,
the road's contrast against the snow beside it, and how much of the frame is clipped to white.
Offline analysis only (ONNX Runtime from the .venv, the same normalisation as the node).

    .venv/bin/python training/seg/analyse_errors.py models/road_unet.onnx data/seg_train --threshold 0.35

Prints the pooled road IoU, then the same split by the road's contrast (median grey level of a
12 px ring round the road minus that of the road) and by clipping (share of pixels >= 254), with
each group's share of all misclassified pixels, then the worst frames.
"""
import argparse
import glob
import os
import sys

import cv2
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from train_unet import load  # noqa: E402
from unet import OnnxRoad  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("model")
    ap.add_argument("folder", help="a `snow_nav sim export` folder (images/, masks/)")
    ap.add_argument("--threshold", type=float, default=0.35, help="road probability threshold")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--worst", type=int, default=10, help="how many of the worst frames to list")
    a = ap.parse_args()
    model = OnnxRoad(a.model, a.threads)
    logit_threshold = np.log(a.threshold / (1 - a.threshold))
    # load() reads the frames in the order of this glob (it exits if there are none)
    data = load(a.folder)
    names = [os.path.basename(f)[:-4] for f in sorted(glob.glob(os.path.join(a.folder, "images", "*.png")))]
    rows = []
    for rgb, mask in data:
        grey = cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY).astype(np.float32)
        truth = mask > 0
        pred = model.logits(rgb) > logit_threshold
        tp, fp, fn = (pred & truth).sum(), (pred & ~truth).sum(), (~pred & truth).sum()
        contrast = np.inf
        if truth.any():
            ring = cv2.dilate(truth.astype(np.uint8), np.ones((25, 25), np.uint8)).astype(bool) & ~truth
            if ring.any():
                contrast = float(np.median(grey[ring]) - np.median(grey[truth]))
        rows.append((tp, fp, fn, contrast, float((grey >= 254).mean()), truth.mean()))
    r = np.array(rows, dtype=float)
    errors = (r[:, 1] + r[:, 2]).sum()

    def iou(sel):
        return r[sel, 0].sum() / max((r[sel, 0] + r[sel, 1] + r[sel, 2]).sum(), 1)

    def split(label, sel):
        print(f"{label}: {sel.sum()} frames, road IoU {iou(sel):.3f}, {((r[sel, 1] + r[sel, 2]).sum() / max(errors, 1)):.0%} "
              f"of the misclassified pixels; the other {(~sel).sum()}: {iou(~sel):.3f}")

    print(f"{len(r)} frames ({(r[:, 5] == 0).sum()} without road): pooled road IoU {iou(np.ones(len(r), bool)):.3f}")
    for lim in (1, 2, 3):
        split(f"road at most {lim} grey level(s) darker than the snow beside it", r[:, 3] <= lim)
    for lim in (0.1, 0.3):
        split(f"more than {lim:.0%} of the frame clipped to white", r[:, 4] > lim)
    per_frame = r[:, 0] / np.maximum(r[:, 0] + r[:, 1] + r[:, 2], 1)
    print("worst frames with road (IoU, road share, contrast, clipped):")
    for k in [k for k in np.argsort(per_frame) if r[k, 5] > 0][:a.worst]:
        print(f"  {names[k]}  {per_frame[k]:.3f}  {r[k, 5]:.3f}  {r[k, 3]:.0f}  {r[k, 4]:.3f}")


if __name__ == "__main__":
    main()
