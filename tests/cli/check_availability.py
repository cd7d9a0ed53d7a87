#!/usr/bin/env python3
"""Checks an availability GeoTIFF against its CSV: gdalinfo opens it (EPSG:4326, the band names),
and every band's pixels, dumped by gdal_translate -of XYZ, equal the CSV columns (the CSV has 6
decimals of the Float32 value: they agree to 5e-7 + float rounding; NaN pixels are empty cells).
Usage: check_availability.py PREFIX"""
import csv
import math
import subprocess
import sys

prefix = sys.argv[1]
info = subprocess.run(["gdalinfo", prefix + ".tif"], capture_output=True, text=True, check=True).stdout
assert 'ID["EPSG",4326]' in info, "GeoTIFF is not in EPSG:4326"
with open(prefix + ".csv", newline="") as f:
    rows = list(csv.DictReader(f))
bands = list(rows[0].keys())[4:]
for name in bands:
    assert "Description = " + name in info, "band " + name + " not described in the GeoTIFF"
ncols = max(int(r["col"]) for r in rows) + 1
checked = 0
for b, name in enumerate(bands, start=1):
    xyz = subprocess.run(["gdal_translate", "-q", "-of", "XYZ", "-b", str(b), prefix + ".tif", "/vsistdout/"],
                         capture_output=True, text=True, check=True).stdout.split("\n")
    values = [line.split()[2] for line in xyz if line.strip()]
    assert len(values) == len(rows), f"band {name}: {len(values)} pixels, CSV has {len(rows)} rows"
    for r in rows:
        k = int(r["row"]) * ncols + int(r["col"])
        tif = float(values[k])
        if r[name] == "":
            assert math.isnan(tif), f"band {name} pixel {k}: {tif}, CSV empty (NaN)"
        else:
            assert abs(tif - float(r[name])) <= 6e-7, f"band {name} pixel {k}: {tif} vs CSV {r[name]}"
        checked += 1
print(f"GeoTIFF equals CSV: {len(bands)} bands, {checked} values")
