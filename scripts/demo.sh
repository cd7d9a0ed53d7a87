#!/usr/bin/env bash
# The main job on demo data the project makes itself: installs what is missing, builds, then
# forecasts GNSS reception along a flight plan over a synthetic forest corridor like the NASA
# Langley pipeline site, with the nominal GPS + GLONASS constellations (no public-domain almanac
# was found in a package the project can install, docs/orbits.md "The demo's orbits"; no other
# real orbit file may be bundled). Run as root on Debian 12.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
GNSSRAY_BUILD_TARGET=gnssray_cli bash scripts/build.sh
bin=$PWD/build/bin/gnssray
out=${GNSSRAY_DEMO_DIR:-$PWD/demo-output}
mkdir -p "$out"
start=$(date -u +%Y-%m-%dT%H:00:00Z)
end=$(date -u -d "$start + 2 hours" +%Y-%m-%dT%H:%M:%SZ)

echo "== 1. a synthetic survey: 20 m trees either side of a 13 m x 75 m clearing (LAS, local ENU frame)"
"$bin" synth corridor -o "$out/corridor.las"
echo "== 2. voxel map and terrain model (0.5 m voxels)"
"$bin" voxelize "$out/corridor.las" -o "$out/corridor.gvx" --quiet
echo "== 3. forecast: 12 waypoints x 5 altitudes (0-40 m above ground) x 13 times ($start to $end)"
"$bin" forecast --map "$out/corridor.gvx" --orbits nominal:GR --plan data/demo_corridor_plan.csv \
  --altitudes 0:40:10 --agl --start "$start" --end "$end" --step 10min --systems GR -o "$out/forecast"
echo "== 4. what the satellites' rays cross at the last waypoint, 0 m above ground, at $start"
ground=$(awk -F, '$1=="WP12" && $4=="0.00" {print $2","$3","$5; exit}' "$out/forecast/forecast.csv")
"$bin" rays --map "$out/corridor.gvx" --orbits nominal:GR --systems GR --at "$start" --lla "$ground"
"$bin" skyplot --map "$out/corridor.gvx" --orbits nominal:GR --systems GR --at "$start" --lla "$ground" -o "$out/sky.svg"
"$bin" skyplot --map "$out/corridor.gvx" --orbits nominal:GR --systems GR --at "$start" --lla "$ground" -o "$out/sky.png"
echo
echo "Open $out/forecast/forecast.html in a browser (self-contained, works offline);"
echo "the sky plot is $out/sky.svg (and .png). docs/forecast.md explains every file."
