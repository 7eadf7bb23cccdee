#!/usr/bin/env bash
# Reproduces the shipped road U-Net (models/road_unet.onnx): installs the training stack
# (Debian's python3-torch, Albumentations and matplotlib in .venv, numpy<2), exports the training
# and validation sets from the simulator, trains, and writes the model, its run record and loss
# curve. Offline job; not part of the test suite. On the 2-core machine width 8 takes 25-45 min (26 and 42 min in two runs).
#
#   scripts/train_seg.sh [--width 8] [--epochs 100] [--out models/road_unet]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
WIDTH=8; EPOCHS=100; OUT="$ROOT/models/road_unet"
while [ $# -gt 0 ]; do
  case "$1" in
    --width) WIDTH="$2"; shift 2;;
    --epochs) EPOCHS="$2"; shift 2;;
    --out) OUT="$2"; shift 2;;
    *) echo "unknown argument $1"; exit 2;;
  esac
done
# shellcheck source=scripts/training_stack.sh
source "$ROOT/scripts/training_stack.sh"
training_stack "import albumentations, matplotlib" albumentations==2.0.8 matplotlib
DATA="$ROOT/data"
[ -f "$DATA/seg_train/meta.jsonl" ] || snow_nav sim export --seeds 0..95 --weather mixed --out "$DATA/seg_train"
[ -f "$DATA/seg_val/meta.jsonl" ] || snow_nav sim export --seeds 20000..20012 --weather test --frames-per-seed 2 --out "$DATA/seg_val"
OMP_NUM_THREADS=2 "$ROOT/.venv/bin/python" "$ROOT/training/seg/train_unet.py" --train "$DATA/seg_train" --val "$DATA/seg_val" \
  --width "$WIDTH" --epochs "$EPOCHS" --seed 0 --out "$OUT"
echo "[train] evaluate with: snow_nav eval seg --model $OUT.onnx"
