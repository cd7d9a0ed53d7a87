"""Ground of `gnssray classify` beside the cloth simulation filter (CSF; Zhang et al., "An easy-to-use
airborne LiDAR data filtering method based on cloth simulation"; PyPI `cloth-simulation-filter`) on the
same points, both scored against the survey's own classes in one run, the way gnssray's tests score
(docs/classify.md, "Agreement with the surveys' own classes"):

- 0.5 m voxels over the file's coordinates in metres (feet converted); each voxel's majority group
  (ground 2, building 6, vegetation 3-5, other; ties to the lower group) under the survey's classes and
  under the prediction; F1 = 2 TP / (2 TP + FP + FN) per group over the voxels;
- points of the withheld classes 7, 12 and 18 vote on neither side; a voxel whose survey points are all
  class 0 or 1 (unlabelled) is left out;
- a survey without class 3 (or 4) compares predicted 3 (or 4) as 1.

CSF runs with the package's defaults (cloth resolution 1.0 m, rigidness 3, time step 0.65, class
threshold 0.5 m, 500 iterations, slope smoothing on), the same for every file. gnssray runs as a user
runs it (`gnssray classify IN -o OUT.las`); its output's classes are scored here with the same code.

usage: python bench/csf_ground.py GNSSRAY_BINARY [DATA_DIR]   (needs cloth-simulation-filter, laspy, lazrs)
Prints one table row per file and writes nothing else; the table in docs/benchmarks.md is its output.
"""
import os
import subprocess
import sys
import tempfile
import time

import CSF
import laspy
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
# file, extra arguments, metres per file unit
FILES = [
    ("Megaplot.laz", [], 1.0),
    ("MixedConifer.laz", [], 1.0),
    ("Topography.laz", [], 1.0),
    ("fusa.laz", [], 1.0),
    ("house.laz", [], 1.0),
    ("lake.laz", ["--crs", "EPSG:32613"], 1.0),  # no CRS in the file: UTM-like metres, any UTM zone will do
    ("las_with_several_extra_byte_bloc.laz", [], 1.0),
    ("sample_c.las", ["--crs", "EPSG:32611"], 1.0),  # no CRS in the file (metres)
    ("warsaw_small.las", ["--crs", "EPSG:2180"], 1.0),
    ("zurich.laz", ["--crs", "EPSG:21781"], 1.0),
    ("autzen_class.las", [], 0.3048),  # labels wrong (docs/classify.md): shown, not a target
    ("file_with_both_wkt_and_geotiff_vlrs.las", [], 1200.0 / 3937.0),  # labels wrong: shown, not a target
]
MIN_POINTS = 500  # a class with fewer points in the file is not scored (too few voxels for an F1)
WITHHELD = (7, 12, 18)


def groups(classes):
    g = np.full(classes.shape, 3, dtype=np.int64)
    g[classes == 2] = 0
    g[classes == 6] = 1
    g[(classes >= 3) & (classes <= 5)] = 2
    return g


def agreement(xyz, truth, predicted, voxel=0.5):
    """F1 of ground, building, vegetation (None where the survey has fewer than MIN_POINTS of it)."""
    keep = ~np.isin(truth, WITHHELD)
    xyz, truth, predicted = xyz[keep], truth[keep], predicted[keep]
    used = set(np.unique(truth).tolist())
    predicted = predicted.copy()
    for c in (3, 4):
        if c not in used:
            predicted[predicted == c] = 1
    key = np.floor(xyz / voxel).astype(np.int64)
    _, cell = np.unique(key, axis=0, return_inverse=True)
    cell = cell.ravel()
    cells = cell.max() + 1
    tv = np.zeros((cells, 4), dtype=np.int64)
    pv = np.zeros((cells, 4), dtype=np.int64)
    np.add.at(tv, (cell, groups(truth)), 1)
    np.add.at(pv, (cell, groups(predicted)), 1)
    labelled = np.zeros(cells, dtype=bool)
    np.logical_or.at(labelled, cell, truth > 1)
    tv, pv = tv[labelled], pv[labelled]
    t, p = tv.argmax(axis=1), pv.argmax(axis=1)  # argmax takes the first (lowest) group on ties
    counts = [(truth == 2).sum(), (truth == 6).sum(), ((truth >= 3) & (truth <= 5)).sum()]
    out = []
    for g in range(3):
        tp = np.sum((t == g) & (p == g))
        denom = np.sum(t == g) + np.sum(p == g)
        out.append(2.0 * tp / denom if counts[g] >= MIN_POINTS and denom > 0 else None)
    return out


def csf_ground(xyz):
    csf = CSF.CSF()
    csf.setPointCloud(np.ascontiguousarray(xyz, dtype=np.float64))
    ground, off = CSF.VecInt(), CSF.VecInt()
    csf.do_filtering(ground, off, False)
    labels = np.ones(len(xyz), dtype=np.uint8)
    labels[np.asarray(ground, dtype=np.int64)] = 2
    return labels


def fmt(v):
    return "-" if v is None else f"{v:.4f}"


def main():
    binary = sys.argv[1]
    data = sys.argv[2] if len(sys.argv) > 2 else os.path.join(HERE, "..", "..", "shared", "data", "lidar")
    print("| file | points | gnssray ground | CSF ground | gnssray building | gnssray vegetation | CSF s | gnssray s |")
    print("|---|---:|---:|---:|---:|---:|---:|---:|")
    with tempfile.TemporaryDirectory() as tmp:
        for name, args, unit in FILES:
            path = os.path.join(data, name)
            if not os.path.exists(path):
                print(f"| {name} | absent | | | | | | |")
                continue
            las = laspy.read(path)
            xyz = np.vstack([las.x, las.y, las.z]).T * unit
            xyz -= xyz.mean(axis=0)
            truth = np.asarray(las.classification, dtype=np.int64)
            start = time.perf_counter()
            csf = csf_ground(xyz).astype(np.int64)
            csf_s = time.perf_counter() - start
            out = os.path.join(tmp, "out.las")
            start = time.perf_counter()
            subprocess.run([binary, "classify", path, "-o", out, "--quiet", *args], check=True, stdout=subprocess.DEVNULL)
            ours_s = time.perf_counter() - start
            ours = np.asarray(laspy.read(out).classification, dtype=np.int64)
            g, b, v = agreement(xyz, truth, ours)
            cg, _, _ = agreement(xyz, truth, csf)
            print(f"| {name} | {len(xyz)} | {fmt(g)} | {fmt(cg)} | {fmt(b)} | {fmt(v)} | {csf_s:.2f} | {ours_s:.2f} |",
                  flush=True)


if __name__ == "__main__":
    main()
