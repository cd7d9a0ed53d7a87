#!/usr/bin/env bash
# The main job on demo data the project makes itself: installs what is missing, builds, then
# runs it. Run as root on Debian 12.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
bash scripts/build.sh
bin=build/bin/gnssray
out=${GNSSRAY_DEMO_DIR:-demo-output}
mkdir -p "$out"

echo "== open-sky DOP over 24 h at the NASA Langley area with the nominal GPS+Galileo constellations"
"$bin" dop --orbits nominal:GE --lla 37.1036,-76.3867,0 --start 2026-12-12T00:00:00Z --end 2026-12-13T00:00:00Z \
  --step 1h --format table | tee "$out/dop.txt"
echo
echo "demo results in $out/"
