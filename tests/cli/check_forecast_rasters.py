#!/usr/bin/env python3
"""Checks the GeoTIFFs of a grid forecast against its summary.csv and forecast.csv with GDAL's own
tools, independently of gnssray's writer and its georeferencing fit:
- gdalinfo -json: the size is the grid's (columns x rows, from the RrCc waypoint names), the CRS
  has the EPSG code asked for, every band has NaN nodata and the name of its summary.csv column
  (or the ISO time of its epoch);
- the raster is north-up (columns go east, rows south: geotransform[1] > 0 > geotransform[5], the
  rotation terms being the grid's meridian convergence); the pixel centres of the geotransform, at raster row rows-1-r (row 0 is the northern grid row)
  and column c, lie on the projection of the waypoint's latitude/longitude by gdaltransform (PROJ;
  for the default UTM zone independent of gnssray's GeographicLib) within 0.01 m (summary.csv's
  8 decimals of a degree are 1.1 mm at most);
- every pixel (read back by gdal_translate -of ENVI, band-sequential Float32) equals the summary.csv
  value parsed and rounded to Float32 exactly (the raster stores the value as printed), or the
  n_usable of forecast.csv for the epoch bands; NaN exactly at the waypoints outside the map's
  terrain box, which `gnssray info MAP` prints (points within 2e-7 deg of its edges, where the
  printed 7 decimals cannot decide, are not asserted either way).
Usage: check_forecast_rasters.py GNSSRAY MAP|- OUTDIR EPSG [--epochs]"""
import csv
import json
import math
import os
import re
import subprocess
import sys
import tempfile

import numpy as np

exe, map_path, out, epsg = sys.argv[1:5]
epochs = "--epochs" in sys.argv[5:]

box = None  # (south, west, north, east) of the map's terrain
if map_path != "-":
    info = subprocess.run([exe, "info", map_path], capture_output=True, text=True, check=True).stdout
    m = re.search(r"terrain:.*lat (\S+) \.\. (\S+), lon (\S+) \.\. (\S+),", info)
    box = (float(m.group(1)), float(m.group(3)), float(m.group(2)), float(m.group(4)))

with open(os.path.join(out, "summary.csv"), newline="") as f:
    summary = list(csv.DictReader(f))
columns = ["min_usable", "mean_usable"] + [k for k in summary[0] if k.startswith("frac_")]
assert len(columns) == 4, columns
grid = {}
for row in summary:
    r, c = map(int, re.fullmatch(r"R(\d+)C(\d+)", row["waypoint"]).groups())
    grid.setdefault(row["alt_m"], {})[(r, c)] = row
rows = 1 + max(r for r, _ in next(iter(grid.values())))
cols = 1 + max(c for _, c in next(iter(grid.values())))
usable = {}
times = []
with open(os.path.join(out, "forecast.csv"), newline="") as f:
    for row in csv.DictReader(f):
        usable[(row["waypoint"], row["alt_m"], row["time"])] = row["n_usable"]
        if row["time"] not in times:
            times.append(row["time"])


def alt_name(alt):
    return alt.rstrip("0").rstrip(".")


def inside(row):
    lat, lon = float(row["lat_deg"]), float(row["lon_deg"])
    if box is None:
        return True
    margin = 2e-7
    if box[0] + margin < lat < box[2] - margin and box[1] + margin < lon < box[3] - margin:
        return True
    if lat < box[0] - margin or lat > box[2] + margin or lon < box[1] - margin or lon > box[3] + margin:
        return False
    return None  # on the edge within the printed precision


def projected(points):
    text = "".join(f"{p['lon_deg']} {p['lat_deg']}\n" for p in points)
    res = subprocess.run(["gdaltransform", "-s_srs", "EPSG:4326", "-t_srs", f"EPSG:{epsg}", "-output_xy"],
                         input=text, capture_output=True, text=True, check=True).stdout.split("\n")
    return [tuple(map(float, line.split()[:2])) for line in res if line.strip()]


def read(path, nbands):
    info = json.loads(subprocess.run(["gdalinfo", "-json", path], capture_output=True, text=True,
                                     check=True).stdout)
    assert info["size"] == [cols, rows], f"{path}: size {info['size']}, grid is {cols} x {rows}"
    wkt = re.sub(r"\s", "", info["coordinateSystem"]["wkt"])
    assert wkt.endswith(f'ID["EPSG",{epsg}]]'), f"{path}: not EPSG:{epsg}: ...{wkt[-40:]}"
    assert len(info["bands"]) == nbands, f"{path}: {len(info['bands'])} bands, expected {nbands}"
    for b in info["bands"]:
        assert b["type"] == "Float32" and b["noDataValue"] == "NaN", f"{path}: band {b['band']} {b}"
    with tempfile.TemporaryDirectory() as tmp:
        raw = os.path.join(tmp, "r.bin")
        subprocess.run(["gdal_translate", "-q", "-of", "ENVI", "-co", "INTERLEAVE=BSQ", path, raw], check=True)
        values = np.fromfile(raw, dtype="<f4").reshape(nbands, rows, cols)
    return info, values


worst = 0.0
counts = {"values": 0, "nodata": 0, "edge": 0}
for alt, points in grid.items():
    info, values = read(os.path.join(out, f"summary_{alt_name(alt)}m.tif"), 4)
    assert [b["description"] for b in info["bands"]] == columns, info["bands"]
    gt = info["geoTransform"]
    assert gt[1] > 0 and gt[5] < 0, f"not north-up (columns east, rows south): {gt}"
    order = sorted(points)
    for (r, c), (x, y) in zip(order, projected([points[k] for k in order])):
        R = rows - 1 - r
        px = gt[0] + (c + 0.5) * gt[1] + (R + 0.5) * gt[2]
        py = gt[3] + (c + 0.5) * gt[4] + (R + 0.5) * gt[5]
        worst = max(worst, math.hypot(px - x, py - y))
        assert math.hypot(px - x, py - y) < 0.01, f"alt {alt} R{r}C{c}: pixel centre {px, py}, point {x, y}"
    if epochs:
        einfo, evalues = read(os.path.join(out, f"usable_{alt_name(alt)}m.tif"), len(times))
        assert [b["description"] for b in einfo["bands"]] == times, einfo["bands"]
        assert einfo["geoTransform"] == gt, "the epoch raster has another georeferencing"
    for (r, c), row in points.items():
        state = inside(row)
        pixel = values[:, rows - 1 - r, c]
        per_epoch = evalues[:, rows - 1 - r, c] if epochs else np.array([], dtype="<f4")
        if state is None:
            counts["edge"] += 1
        if state is False or (state is None and math.isnan(pixel[0])):
            assert np.isnan(pixel).all() and np.isnan(per_epoch).all(), f"alt {alt} R{r}C{c} outside the map: {pixel}"
            counts["nodata"] += 1
            continue
        expected = np.array([float(row[k]) for k in columns], dtype="<f4")
        assert (pixel == expected).all(), f"alt {alt} R{r}C{c}: raster {pixel}, summary.csv {expected}"
        if epochs:
            want = np.array([float(usable[(row["waypoint"], alt, t)]) for t in times], dtype="<f4")
            assert (per_epoch == want).all(), f"alt {alt} R{r}C{c}: epochs {per_epoch}, forecast.csv {want}"
        counts["values"] += 1
print(f"rasters equal summary.csv{' and forecast.csv' if epochs else ''}: {len(grid)} altitudes, {cols} x {rows} px, "
      f"{counts['values']} points with values, {counts['nodata']} nodata, {counts['edge']} on the map's edge; "
      f"pixel centres within {worst:.2e} m of the grid points")
