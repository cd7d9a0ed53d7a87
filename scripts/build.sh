#!/usr/bin/env bash
# Configures and builds gnssray in build/ (Release). Used by demo.sh and test.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"
jobs=$(nproc 2>/dev/null || echo 2)
cmake -S . -B "${GNSSRAY_BUILD_DIR:-build}" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
# GNSSRAY_BUILD_TARGET builds one target (the demo needs only the gnssray command).
cmake --build "${GNSSRAY_BUILD_DIR:-build}" -j "$jobs" ${GNSSRAY_BUILD_TARGET:+--target "$GNSSRAY_BUILD_TARGET"}
