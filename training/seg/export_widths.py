#!/usr/bin/env python3
"""Export untrained U-Nets of several widths (same architecture as the trained one) for the
latency side of the width trade-off: `snow_nav bench seg --model <dir>/unet_w<W>.onnx`.
Latency does not depend on the weights.

    .venv/bin/python training/seg/export_widths.py --out /tmp/unet_widths --widths 8 16 32 64
"""
import argparse
import os
import sys

import torch

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from unet import UNet  # noqa: E402

ap = argparse.ArgumentParser()
ap.add_argument("--out", required=True)
ap.add_argument("--widths", type=int, nargs="+", default=[8, 16, 32, 64])
a = ap.parse_args()
os.makedirs(a.out, exist_ok=True)
for w in a.widths:
    m = UNet(w).eval()
    path = os.path.join(a.out, f"unet_w{w}.onnx")
    torch.onnx.export(m, torch.zeros(1, 3, 240, 320), path, opset_version=17, input_names=["image"], output_names=["logits"],
                      dynamic_axes={"image": {2: "height", 3: "width"}, "logits": {2: "height", 3: "width"}})
    print(f"width {w}: {sum(p.numel() for p in m.parameters()) / 1e6:.2f} M parameters -> {path} ({os.path.getsize(path) / 1e6:.1f} MB)")
