"""The paper's U-Net (Methodology I) with a width parameter, and the input normalisation shared
with the Rust node (rust_nodes/segmentation/src/unet.rs: `normalise`)."""
import numpy as np
import torch
from torch import nn


def block(cin, cout):
    """Two 3x3 convolutions, each followed by BatchNorm and ReLU."""
    return nn.Sequential(
        nn.Conv2d(cin, cout, 3, padding=1, bias=False), nn.BatchNorm2d(cout), nn.ReLU(inplace=True),
        nn.Conv2d(cout, cout, 3, padding=1, bias=False), nn.BatchNorm2d(cout), nn.ReLU(inplace=True),
    )


class UNet(nn.Module):
    """Five levels (width, 2w, 4w, 8w, 16w channels; the paper's is width 64 -> 1024), 2x2 max
    pooling down, 2x2 transposed convolutions up with skip connections, one logit out.
    H and W must be divisible by 16."""

    def __init__(self, width=8, levels=5):
        super().__init__()
        ch = [width * 2 ** i for i in range(levels)]
        self.width = width
        self.down = nn.ModuleList([block(3 if i == 0 else ch[i - 1], c) for i, c in enumerate(ch)])
        self.pool = nn.MaxPool2d(2)
        self.up = nn.ModuleList([nn.ConvTranspose2d(ch[i + 1], ch[i], 2, stride=2) for i in reversed(range(levels - 1))])
        self.dec = nn.ModuleList([block(2 * ch[i], ch[i]) for i in reversed(range(levels - 1))])
        self.head = nn.Conv2d(ch[0], 1, 1)

    def forward(self, x):
        skips = []
        for i, d in enumerate(self.down):
            x = d(x if i == 0 else self.pool(x))
            skips.append(x)
        x = skips.pop()
        for up, dec in zip(self.up, self.dec):
            x = dec(torch.cat([up(x), skips.pop()], dim=1))
        return self.head(x)


def normalise(rgb_u8):
    """HxWx3 uint8 RGB -> 3xHxW float32, each channel to mean 0 / std 1 over the image (so that
    exposure and sun level do not shift the input). The Rust node does exactly this."""
    x = rgb_u8.astype(np.float32) / 255.0
    mean = x.reshape(-1, 3).mean(axis=0)
    std = x.reshape(-1, 3).std(axis=0)
    x = (x - mean) / np.maximum(std, 1e-3)
    return np.ascontiguousarray(x.transpose(2, 0, 1))


class OnnxRoad:
    """An exported road model run by ONNX Runtime on the CPU, as the offline checks use it
    (the node runs the same graph from Rust). `logits(rgb)`: HxW road logits of an HxWx3 uint8
    RGB frame, normalised as above."""

    def __init__(self, path, threads=2):
        import onnxruntime as ort  # only the offline checks need it, not training

        so = ort.SessionOptions()
        so.intra_op_num_threads = threads
        self.session = ort.InferenceSession(path, so, providers=["CPUExecutionProvider"])

    def logits(self, rgb_u8):
        return self.session.run(None, {"image": normalise(rgb_u8)[None]})[0][0, 0]
