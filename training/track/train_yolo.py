#!/usr/bin/env python3
"""Train the UGV detector: YOLOv5n (PyPI `yolov5` 7.0.14, the Ultralytics code) from scratch
on simulator images (no pretrained weights), and export it in YOLOv5's ONNX convention: input
`images` [1,3,S,S] letterboxed RGB 0-1, output [1, N, 5+nc] rows cx cy w h (input pixels),
objectness, class scores, already sigmoid, no NMS in the graph.

    snow_nav sim export --seeds 30000..30400 --weather mixed --frames-per-seed 2 --out data/det_train
    snow_nav sim export --seeds 40000..40030 --weather test --frames-per-seed 2 --out data/det_val
    snow_nav sim export --seeds 30400..30600 --weather mixed --frames-per-seed 6 --out data/det_train2
    .venv/bin/python training/track/train_yolo.py --train data/det_train data/det_train2 --val data/det_val \
        --epochs 80 --out models/ugv_yolov5n

(or scripts/train_track.sh, which does all of it). Writes <out>.onnx (weights stored as float16,
computed in float32: compact_onnx.py), <out>.json (the run:
arguments, per-epoch metrics from YOLOv5's results.csv, time) and <out>_curves.png (YOLOv5's results plot; the shipped one is docs/images/ugv_yolov5n_curves.png).
Augmentation is YOLOv5's own (hyp.scratch-low: mosaic, HSV, scale, translate, left-right flip)
plus up-down flips (a camera looking down has no preferred up).
"""
import argparse
import csv
import json
import os
import shutil
import sys
import tempfile
import time


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--train", required=True, nargs="+", help="snow_nav sim export folder(s) (images/, labels/)")
    ap.add_argument("--negatives", type=float, default=0.2,
                    help="images without the UGV kept, as a fraction of those with it (the rest left out)")
    ap.add_argument("--val", required=True)
    ap.add_argument("--epochs", type=int, default=60)
    ap.add_argument("--batch", type=int, default=16)
    ap.add_argument("--imgsz", type=int, default=320)
    ap.add_argument("--cfg", default="yolov5n.yaml", help="model yaml (yolov5n.yaml = the nano model)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out", required=True, help="output prefix, e.g. models/ugv_yolov5n")
    a = ap.parse_args()

    work = os.path.abspath(a.out + "_run")
    os.makedirs(work, exist_ok=True)
    # YOLOv5 fetches Arial.ttf at start-up (no network here): give it a local font
    os.environ.setdefault("YOLOV5_CONFIG_DIR", work)
    font = "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf"
    if os.path.exists(font):
        for name in ("Arial.ttf", "Arial.Unicode.ttf"):
            dst = os.path.join(os.environ["YOLOV5_CONFIG_DIR"], name)
            if not os.path.exists(dst):
                shutil.copy(font, dst)
    os.environ.setdefault("OMP_NUM_THREADS", str(a.threads))
    import torch  # noqa: E402

    torch.set_num_threads(a.threads)
    import yolov5  # noqa: E402
    from yolov5 import export, train  # noqa: E402

    import random  # noqa: E402

    pos, neg = [], []
    for d in a.train:
        for name in sorted(os.listdir(os.path.join(d, "labels"))):
            img = os.path.abspath(os.path.join(d, "images", name[:-4] + ".png"))
            (pos if os.path.getsize(os.path.join(d, "labels", name)) > 0 else neg).append(img)
    random.Random(a.seed).shuffle(neg)
    neg = neg[: int(round(a.negatives * len(pos)))]
    train_list = os.path.join(work, "train.txt")
    with open(train_list, "w") as f:
        f.write("\n".join(sorted(pos + neg)) + "\n")
    print(f"[train] {len(pos)} images with the UGV, {len(neg)} without")
    data = os.path.join(work, "data.yaml")
    with open(data, "w") as f:
        f.write(f"train: {train_list}\n")
        f.write(f"val: {os.path.abspath(os.path.join(a.val, 'images'))}\n")
        f.write("nc: 1\nnames: ['ugv']\n")
    hyp_src = os.path.join(os.path.dirname(yolov5.__file__), "data", "hyps", "hyp.scratch-low.yaml")
    hyp = os.path.join(work, "hyp.yaml")
    with open(hyp_src) as f:
        lines = [ln for ln in f if not ln.startswith("flipud:")]
    with open(hyp, "w") as f:
        f.writelines(lines)
        f.write("flipud: 0.5  # snow_nav: a downward camera has no preferred up\n")

    t0 = time.time()
    train.run(data=data, cfg=a.cfg, weights="", hyp=hyp, imgsz=a.imgsz, epochs=a.epochs, batch_size=a.batch,
              workers=min(2, a.threads), device="cpu", seed=a.seed, project=work, name="train", exist_ok=True,
              noplots=False, cache="ram", patience=1000)
    train_s = time.time() - t0
    # the last epoch (learning rate decayed), not YOLOv5's "best": the validation set is small
    best = os.path.join(work, "train", "weights", "last.pt")
    export.run(weights=best, include=("onnx",), imgsz=(a.imgsz, a.imgsz), opset=17, device="cpu")
    onnx = best[:-3] + ".onnx"
    # float16 storage of the weights (computed in float32): half the file
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    from compact_onnx import compact  # noqa: E402

    compact(onnx, a.out + ".onnx")
    rows = []
    with open(os.path.join(work, "train", "results.csv")) as f:
        for r in csv.DictReader(f):
            rows.append({k.strip(): float(v) for k, v in r.items()})
    curves = os.path.join(work, "train", "results.png")
    if os.path.exists(curves):
        shutil.copy(curves, a.out + "_curves.png")
    record = {
        "args": vars(a),
        "yolov5": yolov5.__version__,
        "torch": torch.__version__,
        "train_seconds": round(train_s, 1),
        "train_images": {"with_ugv": len(pos), "without": len(neg)},
        "params": sum(p.numel() for p in torch.load(best, map_location="cpu")["model"].parameters()),
        "epochs": rows,
    }
    with open(a.out + ".json", "w") as f:
        json.dump(record, f, indent=1)
    last = rows[-1] if rows else {}
    print(f"[train] done in {train_s / 60:.1f} min: {a.out}.onnx; last epoch val mAP@0.5 "
          f"{last.get('metrics/mAP_0.5', float('nan')):.3f}, mAP@0.5:0.95 {last.get('metrics/mAP_0.5:0.95', float('nan')):.3f}")


if __name__ == "__main__":
    sys.exit(main())
