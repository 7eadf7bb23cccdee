#!/usr/bin/env python3
"""Train the road-segmentation U-Net on a simulator export and write it as ONNX.

    snow_nav sim export --seeds 0..95 --weather mixed --out data/seg_train
    snow_nav sim export --seeds 20000..20012 --weather test --frames-per-seed 2 --out data/seg_val
    .venv/bin/python training/seg/train_unet.py --train data/seg_train --val data/seg_val \
        --width 8 --epochs 80 --out models/unet_w8

(or simply scripts/train_seg.sh, which does all three). Writes <out>.onnx, <out>.json (the run:
arguments, per-epoch loss, validation IoU, time) and <out>_loss.png (the loss curve).
Augmentation as the paper: rotation +-60 deg (p=0.6), horizontal and vertical flips (p=0.5
each), Albumentations' RandomSnow, and our own falling-snow / over-exposure model.
Adam, learning rate from 2e-3 down to 5e-7 (cosine over all steps), BCEWithLogits.
"""
import argparse
import glob
import json
import os
import random
import sys
import time

import albumentations as A
import cv2
import numpy as np
import torch
from torch import nn

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from unet import UNet, normalise  # noqa: E402


class FallingSnow(A.ImageOnlyTransform):
    """Our snow model, in image space as a camera sees weather: a whiteout haze toward the
    bright fog level and an exposure gain, both on linear radiance (sRGB decoded, so a gain of
    1.25 brightens a mid-tone by about 10 % and clips only the brightest snow, as the camera
    does); then sensor noise, which haze does not lower, so the road's contrast against the
    noise falls; then falling flakes (bright discs and short wind streaks)."""

    def __init__(self, p=0.5, max_flakes_per_kpx=6.0, max_haze=0.4, gain=(0.8, 1.25), max_noise=5.0):
        super().__init__(p=p)
        self.max_flakes_per_kpx, self.max_haze, self.gain, self.max_noise = max_flakes_per_kpx, max_haze, gain, max_noise

    def apply(self, img, **params):
        rng = np.random.default_rng(params["seed"])
        h, w = img.shape[:2]
        lin = (img.astype(np.float32) / 255.0) ** 2.2
        fog = min(float(np.percentile(lin, 98)) * rng.uniform(0.95, 1.1), 1.0)
        haze = rng.uniform(0.0, self.max_haze)
        lin = lin * (1 - haze) + fog * haze
        lin = lin * rng.uniform(*self.gain)
        x = 255.0 * np.clip(lin, 0, 1) ** (1 / 2.2)
        x = x + rng.normal(0.0, rng.uniform(0.0, self.max_noise), (h, w, 1)).astype(np.float32)
        flakes = np.zeros((h, w), np.float32)
        wind = rng.uniform(0, 2 * np.pi)
        dx, dy = np.cos(wind), np.sin(wind)
        for _ in range(int(rng.uniform(0, self.max_flakes_per_kpx) * h * w / 1000)):
            cx, cy = rng.uniform(0, w), rng.uniform(0, h)
            size, streak = 0.6 + 2.2 * rng.uniform() ** 2, 4.0 * rng.uniform()
            cv2.line(flakes, (int(cx), int(cy)), (int(cx + dx * streak), int(cy + dy * streak)),
                     float(rng.uniform(0.45, 0.95)), max(1, int(round(size))))
        flakes = cv2.GaussianBlur(flakes, (3, 3), 0)
        bright = rng.uniform(225.0, 255.0)
        x = x * (1 - flakes[..., None]) + bright * flakes[..., None]
        return np.clip(np.round(x), 0, 255).astype(np.uint8)

    def get_params_dependent_on_data(self, params, data):
        return {"seed": int(self.random_generator.integers(0, 2**31 - 1))}

    def get_transform_init_args_names(self):
        return ("max_flakes_per_kpx", "max_haze", "gain", "max_noise")


def augmentation(seed):
    return A.Compose(seed=seed, transforms=[
        A.Rotate(limit=60, p=0.6, border_mode=cv2.BORDER_REFLECT_101),
        A.HorizontalFlip(p=0.5),
        A.VerticalFlip(p=0.5),
        A.RandomSnow(snow_point_range=(0.05, 0.3), brightness_coeff=2.0, p=0.3),
        FallingSnow(p=0.5),
    ])


def load(folder):
    images = sorted(glob.glob(os.path.join(folder, "images", "*.png")))
    if not images:
        sys.exit(f"no images in {folder}/images: export a dataset with `snow_nav sim export`")
    out = []
    for f in images:
        rgb = cv2.cvtColor(cv2.imread(f, cv2.IMREAD_COLOR), cv2.COLOR_BGR2RGB)
        mask = cv2.imread(f.replace(os.sep + "images" + os.sep, os.sep + "masks" + os.sep), cv2.IMREAD_GRAYSCALE)
        out.append((rgb, (mask >= 128).astype(np.uint8)))
    return out


def iou(model, data):
    model.eval()
    tp = fp = fn = 0
    with torch.no_grad():
        for rgb, mask in data:
            logit = model(torch.from_numpy(normalise(rgb))[None])[0, 0].numpy()
            p, t = logit > 0, mask > 0
            tp += int((p & t).sum()); fp += int((p & ~t).sum()); fn += int((~p & t).sum())
    model.train()
    return tp / max(tp + fp + fn, 1)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--train", required=True)
    ap.add_argument("--val", help="a held-aside export for monitoring (never the test seeds)")
    ap.add_argument("--width", type=int, default=8)
    ap.add_argument("--epochs", type=int, default=80)
    ap.add_argument("--batch", type=int, default=4)
    ap.add_argument("--lr", type=float, default=2e-3)
    ap.add_argument("--lr-min", type=float, default=5e-7)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out", required=True, help="path without extension")
    a = ap.parse_args()

    random.seed(a.seed); np.random.seed(a.seed); torch.manual_seed(a.seed)
    torch.set_num_threads(a.threads)
    train, val = load(a.train), (load(a.val) if a.val else [])
    h, w = train[0][0].shape[:2]
    if h % 16 or w % 16:
        sys.exit(f"image size {w}x{h}: both must divide by 16")
    model = UNet(a.width)
    n_params = sum(p.numel() for p in model.parameters())
    steps_per_epoch = (len(train) + a.batch - 1) // a.batch
    total = steps_per_epoch * a.epochs
    opt = torch.optim.Adam(model.parameters(), lr=a.lr)
    sched = torch.optim.lr_scheduler.CosineAnnealingLR(opt, T_max=total, eta_min=a.lr_min)
    loss_fn = nn.BCEWithLogitsLoss()
    aug = augmentation(a.seed)
    print(f"U-Net width {a.width}: {n_params / 1e6:.2f} M parameters; {len(train)} training images {w}x{h}, "
          f"{len(val)} validation; {a.epochs} epochs x {steps_per_epoch} steps", flush=True)
    history, t0 = [], time.time()
    for epoch in range(a.epochs):
        order = np.random.permutation(len(train))
        losses = []
        for s in range(steps_per_epoch):
            xs, ys = [], []
            for i in order[s * a.batch:(s + 1) * a.batch]:
                r = aug(image=train[i][0], mask=train[i][1])
                xs.append(normalise(r["image"]))
                ys.append(r["mask"][None].astype(np.float32))
            x, y = torch.from_numpy(np.stack(xs)), torch.from_numpy(np.stack(ys))
            opt.zero_grad()
            loss = loss_fn(model(x), y)
            loss.backward()
            opt.step()
            sched.step()
            losses.append(loss.item())
        rec = {"epoch": epoch + 1, "loss": float(np.mean(losses)), "lr": sched.get_last_lr()[0], "time_s": time.time() - t0}
        if val and ((epoch + 1) % 5 == 0 or epoch + 1 == a.epochs):
            rec["val_iou"] = iou(model, val)
        history.append(rec)
        eta = (time.time() - t0) / (epoch + 1) * (a.epochs - epoch - 1)
        print(f"epoch {epoch + 1:3d}/{a.epochs} loss {rec['loss']:.4f} lr {rec['lr']:.2e}"
              + (f" val IoU {rec['val_iou']:.3f}" if "val_iou" in rec else "") + f"  ({rec['time_s']:.0f} s, eta {eta:.0f} s)", flush=True)

    model.eval()
    os.makedirs(os.path.dirname(os.path.abspath(a.out)), exist_ok=True)
    torch.onnx.export(model, torch.zeros(1, 3, h, w), a.out + ".onnx", opset_version=17,
                      input_names=["image"], output_names=["logits"],
                      dynamic_axes={"image": {2: "height", 3: "width"}, "logits": {2: "height", 3: "width"}})
    run = {"args": vars(a), "params": n_params, "image_size": [w, h], "n_train": len(train), "n_val": len(val),
           "history": history, "train_time_s": time.time() - t0, "torch": torch.__version__, "albumentations": A.__version__}
    with open(a.out + ".json", "w") as f:
        json.dump(run, f, indent=1)
    plot(history, a)
    print(f"wrote {a.out}.onnx ({os.path.getsize(a.out + '.onnx') / 1e6:.1f} MB), {a.out}.json, {a.out}_loss.png", flush=True)


def plot(history, a):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6, 3.5), dpi=110)
    ax.plot([r["epoch"] for r in history], [r["loss"] for r in history], label="training loss (BCE)")
    ax.set_yscale("log"); ax.set_xlabel("epoch"); ax.set_ylabel("BCEWithLogits loss")
    v = [r for r in history if "val_iou" in r]
    if v:
        ax2 = ax.twinx()
        ax2.plot([r["epoch"] for r in v], [r["val_iou"] for r in v], "o-", color="tab:green", label="validation road IoU")
        ax2.set_ylabel("road IoU"); ax2.set_ylim(0, 1)
        ax2.legend(loc="center right")
    ax.legend(loc="upper right")
    ax.set_title(f"U-Net width {a.width}, {a.epochs} epochs, seed {a.seed}")
    fig.tight_layout()
    fig.savefig(a.out + "_loss.png")


if __name__ == "__main__":
    main()
