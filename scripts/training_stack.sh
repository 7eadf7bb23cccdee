# Sourced by the training scripts: the project's set-up, Debian's PyTorch (apt) and the given pip
# packages in .venv (kept on numpy<2 / torch<2 by constraints.txt, so Debian's torch works),
# then env.sh.   training_stack "import module, ..." pip-spec...
training_stack() {
  local check="$1"; shift
  bash "$ROOT/scripts/setup.sh"
  local SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  if ! /usr/bin/python3 -c "import torch, torchvision" 2>/dev/null; then
    echo "[train] apt: python3-torch python3-torchvision"
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends python3-torch python3-torchvision >/dev/null
  fi
  if ! "$ROOT/.venv/bin/python" -c "$check" 2>/dev/null; then
    echo "[train] pip: $*"
    "$ROOT/.venv/bin/pip" install -q --disable-pip-version-check "$@" -c "$ROOT/constraints.txt"
  fi
  # shellcheck disable=SC1091
  source "$ROOT/env.sh"
}
