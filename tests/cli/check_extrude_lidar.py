"""Footprints plus lidar against numpy: `gnssray extrude FOOTPRINTS --lidar A.laz B.laz --lidar-crs CRS
--roof-percentile 90` on footprints written here around the building clusters of a shared classified
survey (house.laz, UTM 55S; read as EPSG:32755+5711, a compound CRS with orthometric AHD heights, which
PROJ converts through EGM96 both ways), the cloud split in two files. Independent truth: laspy reads the
points, numpy takes the 90th percentile (its default linear method) of the building points (class 6)
inside each footprint (even-odd rule, holes outside) and the 10th percentile of the ground points
(classes 2 and 9) outside it within 3 m of its outline. Each roof and base within 0.1 m (the model
quantises vertices to 1 mm). Then the same footprints in EPSG:4326, reprojected by GDAL's ogr2ogr
(another CRS than the lidar's), must give the same heights within 0.1 m. Last, the Dutch form the
issue names: the survey moved to Delft in RD New (its points shifted, written without a CRS) and read
with --lidar-crs EPSG:7415 (RD New + NAP), the footprints shifted alike in a GeoPackage (ogr2ogr) in
EPSG:28992 (2-D: the model takes the lidar's NAP heights, EPSG:28992+5709).

usage: check_extrude_lidar.py GNSSRAY WORKDIR LAZ   (exit 77: laspy, numpy or lazrs missing)
"""
import json
import os
import shutil
import subprocess
import sys

try:
    import laspy
    import numpy as np
except ImportError as e:
    print("skipping: %s" % e)
    sys.exit(77)

exe, work, laz = sys.argv[1], sys.argv[2], sys.argv[3]
os.makedirs(work, exist_ok=True)
CRS = "EPSG:32755+5711"
TOL = 0.1

las = laspy.read(laz)
x, y, z = np.asarray(las.x), np.asarray(las.y), np.asarray(las.z)
c = np.asarray(las.classification)

# The cloud in two files (A: even records, B: odd), as the "--lidar A.laz B.laz".
try:
    for name, parity in (("A.laz", 0), ("B.laz", 1)):
        part = laspy.LasData(las.header)
        part.points = las.points[np.arange(parity, len(las.points), 2)].copy()
        part.write(os.path.join(work, name))
except Exception as e:  # no LAZ backend for laspy
    print("skipping: cannot write LAZ with laspy (%s)" % e)
    sys.exit(77)

# Building clusters: 1 m cells of class-6 points, 8-connected.
b = c == 6
x0, y0 = np.floor(x.min()), np.floor(y.min())
cells = set(zip(np.floor(x[b] - x0).astype(int).tolist(), np.floor(y[b] - y0).astype(int).tolist()))
seen, clusters = set(), []
for s in cells:
    if s in seen:
        continue
    stack, comp = [s], []
    seen.add(s)
    while stack:
        p = stack.pop()
        comp.append(p)
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                q = (p[0] + dx, p[1] + dy)
                if q in cells and q not in seen:
                    seen.add(q)
                    stack.append(q)
    clusters.append(np.array(comp))
clusters.sort(key=len, reverse=True)
assert len(clusters) >= 2, "expected two building clusters in %s" % laz


def rect(xa, ya, xb, yb, cw=False):
    r = [[xa, ya], [xb, ya], [xb, yb], [xa, yb]]
    r = r[::-1] if cw else r
    return r + [r[0]]


features = []
for k, comp in enumerate(clusters[:2]):
    lo = comp.min(0) + [x0, y0]
    hi = comp.max(0) + 1 + [x0, y0]
    rings = [rect(lo[0] + 0.5, lo[1] + 0.5, hi[0] - 0.5, hi[1] - 0.5)]
    if k == 0:  # a courtyard of 4 m x 4 m in the middle of the largest
        m = (lo + hi) / 2
        rings.append(rect(m[0] - 2, m[1] - 2, m[0] + 2, m[1] + 2, cw=True))
    features.append({"type": "Feature", "properties": {"id": "bldg%d" % k},
                     "geometry": {"type": "Polygon", "coordinates": rings}})
# A lot with no building points: no lidar roof, skipped with the reason.
ex, ey = x.max() - 8, y.min() + 2
features.append({"type": "Feature", "properties": {"id": "lot"},
                 "geometry": {"type": "Polygon", "coordinates": [rect(ex, ey, ex + 5, ey + 5)]}})
geojson = {"type": "FeatureCollection", "crs": {"type": "name", "properties": {"name": "urn:ogc:def:crs:EPSG::32755"}},
           "features": features}
fp = os.path.join(work, "footprints.geojson")
with open(fp, "w") as f:
    json.dump(geojson, f)


def inside(rings):
    ins = np.zeros(x.shape, bool)
    for r in rings:
        r = r[:-1]
        for i in range(len(r)):
            (ax, ay), (bx, by) = r[i], r[(i + 1) % len(r)]
            if ay == by:
                continue
            ins ^= ((ay > y) != (by > y)) & (x < (bx - ax) * (y - ay) / (by - ay) + ax)
    return ins


def outline_distance(rings):
    d = np.full(x.shape, np.inf)
    for r in rings:
        for (ax, ay), (bx, by) in zip(r[:-1], r[1:]):
            dx, dy = bx - ax, by - ay
            t = np.clip(((x - ax) * dx + (y - ay) * dy) / (dx * dx + dy * dy), 0, 1)
            d = np.minimum(d, np.hypot(ax + t * dx - x, ay + t * dy - y))
    return d


truth = {}
for feat in features[:2]:
    rings = feat["geometry"]["coordinates"]
    ins = inside(rings)
    roof = z[(c == 6) & ins]
    ground = z[np.isin(c, [2, 9]) & ~ins & (outline_distance(rings) <= 3.0)]
    truth[feat["properties"]["id"]] = (np.percentile(roof, 90), np.percentile(ground, 10), len(roof))


def extrude(footprints, out, crs=CRS, prefix=""):
    r = subprocess.run([exe, "extrude", footprints, "--lidar", os.path.join(work, prefix + "A.laz"),
                        os.path.join(work, prefix + "B.laz"), "--lidar-crs", crs, "--roof-percentile", "90", "-o", out,
                        "--quiet"],
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        raise SystemExit("FAIL: gnssray extrude exited %d\n%s%s" % (r.returncode, r.stdout, r.stderr))
    assert "skipped lot" in r.stdout and "lidar" in r.stdout, r.stdout
    doc = json.load(open(out))
    expected_crs = "crs-compound?1=https://www.opengis.net/def/crs/EPSG/0/28992&2=" if crs == "EPSG:7415" else ""
    assert expected_crs in doc["metadata"]["referenceSystem"], doc["metadata"]["referenceSystem"]
    s, t = doc["transform"]["scale"], doc["transform"]["translate"]
    heights = {}
    for oid, obj in doc["CityObjects"].items():
        zs = []

        def walk(j):
            if isinstance(j, int):
                zs.append(doc["vertices"][j][2] * s[2] + t[2])
            else:
                for e in j:
                    walk(e)

        walk(obj["geometry"][0]["boundaries"])
        heights[oid] = (max(zs), min(zs))
    return heights


# The Dutch form: points and footprints moved by (DX, DY) into RD New near Delft.
DX, DY = 85000.0 - x0, 446000.0 - y0
for name in ("A.laz", "B.laz"):
    moved = laspy.read(os.path.join(work, name))
    moved.x = np.asarray(moved.x) + DX
    moved.y = np.asarray(moved.y) + DY
    moved.header.vlrs = [v for v in moved.header.vlrs if "GeoKey" not in type(v).__name__ and "Wkt" not in type(v).__name__]
    moved.write(os.path.join(work, "rd_" + name))
rd = json.loads(json.dumps(geojson))
rd["crs"]["properties"]["name"] = "urn:ogc:def:crs:EPSG::28992"
for feat in rd["features"]:
    feat["geometry"]["coordinates"] = [[[p[0] + DX, p[1] + DY] for p in r] for r in feat["geometry"]["coordinates"]]
rd_json = os.path.join(work, "footprints_rd.geojson")
with open(rd_json, "w") as f:
    json.dump(rd, f)

worst = 0.0
for label, footprints in (("EPSG:32755", fp), ("EPSG:4326", None), ("EPSG:28992 GeoPackage", "gpkg")):
    crs, prefix = CRS, ""
    if footprints == "gpkg":
        ogr = shutil.which("ogr2ogr")
        if not ogr:
            print("ogr2ogr absent: the GeoPackage footprints are not checked")
            break
        footprints = os.path.join(work, "footprints_rd.gpkg")
        if os.path.exists(footprints):
            os.remove(footprints)
        subprocess.run([ogr, "-f", "GPKG", footprints, rd_json], check=True)
        crs, prefix = "EPSG:7415", "rd_"
    elif footprints is None:
        ogr = shutil.which("ogr2ogr")
        if not ogr:
            print("ogr2ogr absent: the EPSG:4326 footprints are not checked")
            break
        footprints = os.path.join(work, "footprints_4326.geojson")
        if os.path.exists(footprints):
            os.remove(footprints)
        subprocess.run([ogr, "-f", "GeoJSON", "-t_srs", "EPSG:4326", "-lco", "COORDINATE_PRECISION=10", footprints, fp],
                       check=True)
    got = extrude(footprints, os.path.join(work, "city_%d.json" % len(label)), crs, prefix)
    for bid, (roof, base, n) in truth.items():
        top, bottom = got[bid]
        worst = max(worst, abs(top - roof), abs(bottom - base))
        assert abs(top - roof) <= TOL, (label, bid, top, roof)
        assert abs(bottom - base) <= TOL, (label, bid, bottom, base)
        print("%s %s: roof %.3f m (numpy %.3f, %d points), base %.3f m (numpy %.3f)" % (label, bid, top, roof, n,
                                                                                        bottom, base))
print("roofs and bases within %.1f m of numpy: largest difference %.3f m" % (TOL, worst))
