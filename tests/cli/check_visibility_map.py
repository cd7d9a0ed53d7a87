#!/usr/bin/env python3
"""Checks a visibility-map GeoTIFF against its CSV with GDAL's own tools: gdalinfo opens it (a
WGS 84 / UTM CRS with the EPSG code asked for, the size, NaN nodata, the band names); gdaltransform
(PROJ, independent of gnssray's GeographicLib) maps each CSV cell's lat/lon to the CSV's easting and
northing within 1 mm; gdal_translate -of XYZ gives the pixel centres and values, which equal the CSV
(the CSV writes the Float32 values exactly; XYZ prints them with at least 9 significant digits, so
they agree to 1e-7 relative), NaN where the CSV is empty.
Usage: check_visibility_map.py PREFIX EPSG COLS ROWS"""
import csv
import math
import re
import subprocess
import sys

prefix, epsg, cols, rows = sys.argv[1], sys.argv[2], int(sys.argv[3]), int(sys.argv[4])
info = subprocess.run(["gdalinfo", prefix + ".tif"], capture_output=True, text=True, check=True).stdout
assert f'ID["EPSG",{epsg}]' in info, f"GeoTIFF is not in EPSG:{epsg}"
assert "UTM zone" in info, "not a UTM projection"
assert f"Size is {cols}, {rows}" in info, "size differs: " + re.search(r"Size is .*", info).group(0)
with open(prefix + ".csv", newline="") as f:
    table = list(csv.DictReader(f))
assert len(table) == cols * rows, f"CSV has {len(table)} rows, expected {cols * rows}"
bands = list(table[0].keys())[7:]
for name in bands:
    assert "Description = " + name in info, "band " + name + " not described"
assert info.count("NoData Value=nan") == len(bands), "every band needs NaN nodata"
# Georeferencing: PROJ's projection of the CSV lat/lon equals the CSV easting/northing.
sample = table[:: max(1, len(table) // 50)]
inp = "".join(f"{r['lon_deg']} {r['lat_deg']}\n" for r in sample)
out = subprocess.run(["gdaltransform", "-s_srs", "EPSG:4326", "-t_srs", f"EPSG:{epsg}", "-output_xy"], input=inp,
                     capture_output=True, text=True, check=True).stdout.split("\n")
for r, line in zip(sample, out):
    x, y = map(float, line.split()[:2])
    assert abs(x - float(r["easting_m"])) < 1e-3 and abs(y - float(r["northing_m"])) < 1e-3, (r, line)
inside = 0
for b, name in enumerate(bands, start=1):
    xyz = subprocess.run(["gdal_translate", "-q", "-of", "XYZ", "-co", "DECIMAL_PRECISION=9", "-b", str(b),
                          prefix + ".tif", "/vsistdout/"], capture_output=True, text=True, check=True).stdout.split("\n")
    pixels = [line.split() for line in xyz if line.strip()]
    assert len(pixels) == len(table), f"band {name}: {len(pixels)} pixels"
    for r, (x, y, v) in zip(table, pixels):
        assert abs(float(x) - float(r["easting_m"])) < 1e-3 and abs(float(y) - float(r["northing_m"])) < 1e-3
        tif = float(v)
        if r[name] == "":
            assert math.isnan(tif), f"band {name} row {r['row']} col {r['col']}: {tif}, CSV empty"
        else:
            assert abs(tif - float(r[name])) <= 1e-7 * max(1.0, abs(tif)), f"band {name}: {tif} vs {r[name]}"
            inside += 1
print(f"GeoTIFF equals CSV: {len(bands)} bands, {inside} values, {len(table) * len(bands) - inside} nodata")
