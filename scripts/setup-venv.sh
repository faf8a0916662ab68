#!/usr/bin/env bash
# Create (or update) the project's virtual environment and install the package into it.
#   scripts/setup-venv.sh VENV_DIR [EXTRAS]
# Where a CPU build of torch 2.13.0 lies in pip's local wheel directory (as on CPU-only build
# machines), it is installed first, so the torch requirement of stable-baselines3 is already
# met and pip does not pull a multi-GB CUDA build. Elsewhere pip resolves torch as usual:
# users are never pinned to one torch release.
set -euo pipefail
venv="${1:-.venv}"
extras="${2:-}"
python="${PYTHON:-python3}"
[ -x "$venv/bin/python" ] || "$python" -m venv "$venv"
pip=("$venv/bin/python" -m pip --disable-pip-version-check)
if ! "$venv/bin/python" -c "import torch" 2>/dev/null; then
  if "${pip[@]}" install -q --no-index --no-deps "torch==2.13.0" 2>/dev/null; then
    "${pip[@]}" install -q "torch==2.13.0"   # fills in torch's own dependencies
  fi
fi
"${pip[@]}" install -q -e ".${extras:+[$extras]}"
