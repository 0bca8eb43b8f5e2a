#!/usr/bin/env bash
# Set up hri-formal on a fresh Debian machine: build packages, the virtual environment in
# .venv/, pynusmv 1.0rc8 built from source (cached in ~/.cache/hri-formal), the NuSMV executable
# on the environment's PATH, and the project with its Python dependencies.
# Safe to run again: every step that is already done is skipped.
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/.." && pwd)
cd "$ROOT"
PY=${PYTHON:-python3}
# The pynusmv build is cached per user, so every clone on this machine reuses it.
PYV=$("$PY" -c 'import sys; print("%d.%d" % sys.version_info[:2])')
CACHE=${HRI_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/hri-formal}/pynusmv-py$PYV

# chromium: the browser the report test drives through playwright (never `playwright install`:
# it downloads a browser; see ../shared/notes/browser-testing.md).
APT_PKGS="gcc g++ make flex bison swig patchelf unzip libreadline-dev libexpat1-dev chromium"
missing=""
for p in $APT_PKGS; do dpkg -s "$p" >/dev/null 2>&1 || missing="$missing $p"; done
if [ -n "$missing" ]; then
    echo "setup: installing Debian packages:$missing"
    SUDO=""; [ "$(id -u)" -eq 0 ] || SUDO="sudo"
    $SUDO apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq $missing >/dev/null
fi

if [ ! -x .venv/bin/python ]; then
    echo "setup: creating .venv"
    "$PY" -m venv .venv
    .venv/bin/python -m pip install --quiet --upgrade pip
fi

tools/build_pynusmv.sh "$ROOT/.venv/bin/python" "$CACHE"

if ! .venv/bin/python -c "import pynusmv" >/dev/null 2>&1; then
    .venv/bin/python -m pip install --quiet --no-deps "$CACHE"/wheel/pynusmv-*.whl
    .venv/bin/python -m pip install --quiet pyparsing
fi
install -m 755 "$CACHE/bin/NuSMV" .venv/bin/NuSMV

stamp=.venv/.hri-installed
if [ ! -f "$stamp" ] || [ pyproject.toml -nt "$stamp" ]; then
    echo "setup: installing hri-formal and its dependencies"
    .venv/bin/python -m pip install --quiet --find-links "$CACHE/wheel" -e ".[dev]"
    touch "$stamp"
fi
.venv/bin/python -c "import hri_formal, pynusmv" && echo "setup: ready (.venv/bin/hri)"
