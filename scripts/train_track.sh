#!/usr/bin/env bash
# Reproduces the shipped UGV detector (models/ugv_yolov5n.onnx): installs the training stack
# (Debian's python3-torch, PyPI yolov5 7.0.14 and onnx in .venv, numpy<2 / torch<2 kept by
# constraints.txt), exports the training and validation images from the simulator, trains
# YOLOv5n from scratch (no pretrained weights) and exports it in YOLOv5's ONNX layout.
# Offline job; not part of the test suite. On the 2-core machine 80 epochs take about 55 min.
#
#   scripts/train_track.sh [--epochs 80] [--out models/ugv_yolov5n]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
EPOCHS=80; OUT="$ROOT/models/ugv_yolov5n"
while [ $# -gt 0 ]; do
  case "$1" in
    --epochs) EPOCHS="$2"; shift 2;;
    --out) OUT="$2"; shift 2;;
    *) echo "unknown argument $1"; exit 2;;
  esac
done
# shellcheck source=scripts/training_stack.sh
source "$ROOT/scripts/training_stack.sh"
training_stack "import yolov5, onnx" yolov5==7.0.14 onnx==1.17.0
DATA="$ROOT/data"
[ -f "$DATA/det_train/meta.jsonl" ] || snow_nav sim export --seeds 30000..30400 --weather mixed --frames-per-seed 2 --out "$DATA/det_train"
[ -f "$DATA/det_train2/meta.jsonl" ] || snow_nav sim export --seeds 30400..30600 --weather mixed --frames-per-seed 6 --out "$DATA/det_train2"
[ -f "$DATA/det_val/meta.jsonl" ] || snow_nav sim export --seeds 40000..40030 --weather test --frames-per-seed 2 --out "$DATA/det_val"
"$ROOT/.venv/bin/python" "$ROOT/training/track/train_yolo.py" --train "$DATA/det_train" "$DATA/det_train2" --val "$DATA/det_val" \
  --epochs "$EPOCHS" --seed 0 --out "$OUT"
echo "[train] evaluate with: snow_nav eval track --model $OUT.onnx"
