#!/usr/bin/env python3
"""How much of the frame our snow model (train_unet.FallingSnow) clips to white, against the
simulator's own frames: the check behind docs/segmentation.md "What was wrong with the snow model".

    .venv/bin/python training/seg/check_snow_model.py data/seg_train [SIM_EXPORT ...]

Applies the model (p = 1) to 300 draws over the training images and prints the median share of
saturated pixels, the share of draws with more than half / 80 % of the frame saturated, and the
road's contrast against a 12-px ring round it; then the saturated shares of each export given
(e.g. `snow_nav sim export --seeds 20200..20220 --weather overexposed --out /tmp/ox`)."""
import glob
import os
import sys

import cv2
import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from train_unet import FallingSnow, load  # noqa: E402


def saturated(img):
    return float((img.mean(axis=2) >= 254).mean())


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    data = load(sys.argv[1])
    snow, rng = FallingSnow(p=1.0), np.random.default_rng(0)
    sat, contrast = [], []
    for k in range(300):
        rgb, mask = data[k % len(data)]
        out = snow.apply(rgb, seed=int(rng.integers(1 << 30)))
        sat.append(saturated(out))
        if mask.sum() >= 500:
            ring = (cv2.dilate(mask, np.ones((25, 25), np.uint8)) > 0) & (mask == 0)
            g = out.mean(axis=2)
            contrast.append(abs(g[mask > 0].mean() - g[ring].mean()))
    sat, contrast = np.array(sat), np.array(contrast)
    print(f"snow model, 300 draws: median saturated {np.median(sat):.2f}, draws > 50 % saturated {(sat > .5).mean():.2f}, "
          f"> 80 % {(sat > .8).mean():.2f}; road contrast median {np.median(contrast):.2f} grey levels, "
          f"< 1 level in {(contrast < 1).mean():.2f}")
    for folder in sys.argv[2:]:
        s = np.array([saturated(cv2.imread(f)) for f in sorted(glob.glob(os.path.join(folder, "images", "*.png")))])
        print(f"{folder}: {len(s)} frames, median saturated {np.median(s):.2f}, > 50 % {(s > .5).mean():.2f}, > 80 % {(s > .8).mean():.2f}")


if __name__ == "__main__":
    main()
