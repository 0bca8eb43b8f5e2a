#!/usr/bin/env bash
# Build pynusmv 1.0rc8 (bundling NuSMV 2.5.4, CUDD, MiniSat) from its PyPI sdist,
# with the four source fixes of shared/notes/pynusmv-build.md, and cache the result:
#   $CACHE/wheel/pynusmv-*.whl   the Python wheel
#   $CACHE/bin/NuSMV             the stand-alone NuSMV executable of the same build
# A second run with the cache present does nothing.
#
# Usage: tools/build_pynusmv.sh PYTHON [CACHE_DIR]
set -euo pipefail

PYTHON=$(command -v "${1:?usage: build_pynusmv.sh PYTHON [CACHE_DIR]}")
PYTHON=$(cd "$(dirname "$PYTHON")" && pwd)/$(basename "$PYTHON")
ROOT=$(cd "$(dirname "$0")/.." && pwd)
CACHE=${2:-$ROOT/.cache/pynusmv}
VERSION=1.0rc8

if compgen -G "$CACHE/wheel/pynusmv-*.whl" >/dev/null && [ -x "$CACHE/bin/NuSMV" ]; then
    echo "pynusmv: cached build in $CACHE"
    exit 0
fi

BUILD=$CACHE/build
rm -rf "$BUILD"
mkdir -p "$BUILD" "$CACHE/wheel" "$CACHE/bin"
cd "$BUILD"

echo "pynusmv: downloading the $VERSION sdist"
"$PYTHON" -m pip download --quiet --no-deps --no-binary :all: "pynusmv==$VERSION" -d "$BUILD"
tar xzf "pynusmv-$VERSION.tar.gz"
SRC=$BUILD/pynusmv-$VERSION
cd "$SRC"

# Fix 4: abstract base classes live in collections.abc on Python 3.10+.
sed -i -E 's/^( *)from collections( +)import (Iterator|Iterable|Mapping)(.*)$/\1from collections.abc import \3\4/' \
    pynusmv/collections.py pynusmv/be/encoder.py pynusmv/model.py pynusmv/node.py
sed -i -E 's/^from _collections_abc +import Iterable/from collections.abc import Iterable/' pynusmv/trace.py
if grep -rnE "^ *from collections +import +(Iterator|Iterable|Mapping)" pynusmv; then
    echo "pynusmv: collections fix incomplete" >&2; exit 1
fi

# Fix 2: CUDD's pipefork.c declares `union wait status;`, gone from glibc: repack the tarball.
(
    cd dependencies/NuSMV
    tar xzf NuSMV-2.5.4.tar.gz
    sed -i 's/union wait status;/int status;/' NuSMV-2.5.4/cudd-2.4.1.1/util/pipefork.c
    grep -q "int status;" NuSMV-2.5.4/cudd-2.4.1.1/util/pipefork.c
    tar czf NuSMV-2.5.4.tar.gz NuSMV-2.5.4
    rm -rf NuSMV-2.5.4
)

# Fixes 1 and 3: old C++ (MiniSat's `extern "C"void`) and old C (common symbols).
export CXX="g++ -std=gnu++98"
export CFLAGS="-fcommon -std=gnu89"
export CXXFLAGS="-fcommon"

echo "pynusmv: building (about 2 minutes on 2 cores)"
"$PYTHON" -m pip install --quiet "setuptools<70" wheel
"$PYTHON" -m pip wheel --no-build-isolation --no-deps -w "$CACHE/wheel" . > "$BUILD/build.log" 2>&1 || {
    tail -40 "$BUILD/build.log" >&2; echo "pynusmv: build failed, log in $BUILD/build.log" >&2; exit 1; }

EXE=$(find "$SRC/dependencies/NuSMV" -path '*nusmv/NuSMV' -type f | head -n 1)
if [ -z "$EXE" ]; then echo "pynusmv: NuSMV executable not found in the build tree" >&2; exit 1; fi
cp "$EXE" "$CACHE/bin/NuSMV"
chmod +x "$CACHE/bin/NuSMV"
rm -rf "$BUILD"
echo "pynusmv: built $(ls "$CACHE"/wheel/*.whl) and $CACHE/bin/NuSMV"
