#!/usr/bin/env bash
# Installs what is missing, builds, and runs every test (ctest). Run as root on Debian 12.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
ctest --test-dir "${GNSSRAY_BUILD_DIR:-build}" -j "$(nproc 2>/dev/null || echo 2)" --output-on-failure
