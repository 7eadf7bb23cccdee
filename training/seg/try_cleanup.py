#!/usr/bin/env python3
"""Would cleaning the thresholded mask help? Scores a road model (or the mean probability of
several: an ensemble) on an exported dataset with the plain threshold and with a few clean-ups after it (road blobs under N px dropped, holes under N px
filled, a median filter, the probability blurred before the threshold). Offline check only; the
node does not clean its masks. Choose on the monitoring export, never on the test seeds.

    .venv/bin/python training/seg/try_cleanup.py models/road_unet.onnx data/seg_val --threshold 0.35
    .venv/bin/python training/seg/try_cleanup.py models/road_unet.onnx other.onnx data/seg_val

Prints pooled road IoU and pixel accuracy for each variant.
"""
import argparse
import os
import sys

import cv2
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from train_unet import load  # noqa: E402
from unet import OnnxRoad  # noqa: E402


def drop_small(mask, min_px):
    """`mask` with its 8-connected True blobs under `min_px` pixels set False."""
    n, lab, stats, _ = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=8)
    small = np.zeros(n, bool)
    small[1:] = stats[1:, cv2.CC_STAT_AREA] < min_px
    return mask & ~small[lab]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("models", nargs="+", help="one model, or several (their probabilities averaged)")
    ap.add_argument("folder", help="a `snow_nav sim export` folder (images/, masks/)")
    ap.add_argument("--threshold", type=float, default=0.35, help="road probability threshold")
    ap.add_argument("--threads", type=int, default=1)
    a = ap.parse_args()
    models = [OnnxRoad(m, a.threads) for m in a.models]
    frames = []
    for rgb, mask in load(a.folder):
        prob = np.mean([1.0 / (1.0 + np.exp(-m.logits(rgb))) for m in models], axis=0)
        frames.append((prob, mask > 0))
    t = a.threshold
    variants = [("threshold only", lambda p: p > t)]
    for px in (50, 200, 800, 2000):
        variants.append((f"road blobs under {px} px dropped", lambda p, px=px: drop_small(p > t, px)))
        variants.append((f"holes under {px} px filled", lambda p, px=px: ~drop_small(~(p > t), px)))
    for k in (3, 5, 7):
        variants.append((f"{k}x{k} median of the mask", lambda p, k=k: cv2.medianBlur((p > t).astype(np.uint8) * 255, k) > 127))
        variants.append((f"probability blurred {k}x{k}", lambda p, k=k: cv2.GaussianBlur(p.astype(np.float32), (k, k), 0) > t))
    print(f"{len(frames)} frames, {len(models)} model(s), threshold {t}")
    for name, f in variants:
        tp = fp = fn = n = 0
        for p, truth in frames:
            q = f(p)
            tp += (q & truth).sum()
            fp += (q & ~truth).sum()
            fn += (~q & truth).sum()
            n += truth.size
        print(f"  {name:36s} road IoU {tp / max(tp + fp + fn, 1):.4f}  pixel accuracy {1 - (fp + fn) / n:.4f}")


if __name__ == "__main__":
    main()
