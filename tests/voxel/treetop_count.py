#!/usr/bin/env python3
"""Independent tree count of a classified forest plot, for checking gnssray's tree segmentation
(issue 10): treetops as local maxima of a canopy height model, a method that shares nothing with
src/voxel/trees.cpp (points, not voxels; a variable window by height, not a fixed radius; no
watershed).

  1. Ground: the lowest ground-class return per 2 m cell; empty cells take the mean of their
     filled neighbours, repeatedly, until none is empty.
  2. CHM: the highest vegetation-class return per cell (cell edge --cell, m) minus the ground of
     its 2 m cell; empty cells are 0 (no canopy). Smoothed by a Gaussian of --sigma (m).
  3. Treetops: cells at least --min-height (m) high that are the highest cell within a disc of
     diameter CW(h) = 2.51503 + 0.00901 h^2 (m, h the cell's height), the crown width against
     height of Popescu & Wynne (2004), or with --window deciduous their deciduous fit
     CW = 3.75105 + 0.17919 h + 0.01241 h^2. Ties go to the first cell in scan order.

--variants prints the count for every combination of cell (0.5, 1 m), smoothing (0, 0.5, 1 m)
and window: the spread is the method's own uncertainty. Reads LAS/LAZ with laspy (+ lazrs).

usage: treetop_count.py FILE [--veg 5] [--ground 2] [--cell 1] [--sigma 1] [--window popescu]
                             [--min-height 2] [--variants]
"""
import argparse
import sys

import numpy as np

WINDOWS = {
    "popescu": lambda h: 2.51503 + 0.00901 * h * h,
    "deciduous": lambda h: 3.75105 + 0.17919 * h + 0.01241 * h * h,
}


def read_points(path):
    try:
        import laspy
    except ImportError:
        sys.exit("treetop_count.py needs laspy (and lazrs for LAZ): pip install laspy lazrs")
    las = laspy.read(path)
    return np.asarray(las.x), np.asarray(las.y), np.asarray(las.z), np.asarray(las.classification)


def ground_model(x, y, z, cls, ground_class, x0, y0, cell=2.0):
    gi = ((x - x0) // cell).astype(int)
    gj = ((y - y0) // cell).astype(int)
    shape = (gi.max() + 1, gj.max() + 1)
    dtm = np.full(shape, np.inf)
    g = cls == ground_class
    if not g.any():
        sys.exit("no ground points (class %d)" % ground_class)
    np.minimum.at(dtm, (gi[g], gj[g]), z[g])
    while np.isinf(dtm).any():
        p = np.pad(dtm, 1, constant_values=np.inf)
        near = np.stack([p[1 + a:shape[0] + 1 + a, 1 + b:shape[1] + 1 + b] for a in (-1, 0, 1) for b in (-1, 0, 1)])
        filled = np.isfinite(near)
        count = filled.sum(0)
        total = np.where(filled, near, 0.0).sum(0)
        dtm = np.where(np.isinf(dtm) & (count > 0), total / np.maximum(count, 1), dtm)
    return dtm, gi, gj


def gaussian(chm, sigma_cells):
    if sigma_cells <= 0:
        return chm
    r = int(np.ceil(3 * sigma_cells))
    k = np.exp(-0.5 * (np.arange(-r, r + 1) / sigma_cells) ** 2)
    k /= k.sum()
    out = np.apply_along_axis(lambda a: np.convolve(a, k, mode="same"), 0, chm)
    return np.apply_along_axis(lambda a: np.convolve(a, k, mode="same"), 1, out)


def count_treetops(points, veg_class=5, ground_class=2, cell=1.0, sigma=1.0, window="popescu", min_height=2.0):
    x, y, z, cls = points
    x0, y0 = x.min(), y.min()
    dtm, gi, gj = ground_model(x, y, z, cls, ground_class, x0, y0)
    v = cls == veg_class
    i = ((x[v] - x0) // cell).astype(int)
    j = ((y[v] - y0) // cell).astype(int)
    nx, ny = int((x.max() - x0) // cell) + 1, int((y.max() - y0) // cell) + 1
    chm = np.zeros((nx, ny))
    np.maximum.at(chm, (i, j), z[v] - dtm[gi[v], gj[v]])
    chm = gaussian(chm, sigma / cell)
    top = chm >= min_height
    if not top.any():
        return 0
    radius = WINDOWS[window](chm) / 2.0 / cell  # cells
    reach = int(np.ceil(radius[top].max()))
    padded = np.pad(chm, reach, constant_values=-np.inf)
    for a in range(-reach, reach + 1):
        for b in range(-reach, reach + 1):
            if a == 0 and b == 0:
                continue
            near = padded[reach + a:reach + a + nx, reach + b:reach + b + ny]
            earlier = a < 0 or (a == 0 and b < 0)
            beats = (near > chm) | ((near == chm) & earlier)
            top &= ~((np.hypot(a, b) <= radius) & beats)
    return int(top.sum())


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("file")
    ap.add_argument("--veg", type=int, default=5, help="vegetation class (default 5)")
    ap.add_argument("--ground", type=int, default=2, help="ground class (default 2)")
    ap.add_argument("--cell", type=float, default=1.0, help="CHM cell edge (m)")
    ap.add_argument("--sigma", type=float, default=1.0, help="Gaussian smoothing (m), 0: none")
    ap.add_argument("--window", choices=sorted(WINDOWS), default="popescu")
    ap.add_argument("--min-height", type=float, default=2.0, help="lowest treetop (m above ground)")
    ap.add_argument("--variants", action="store_true", help="every cell / smoothing / window combination")
    a = ap.parse_args()
    points = read_points(a.file)
    if not a.variants:
        print(count_treetops(points, a.veg, a.ground, a.cell, a.sigma, a.window, a.min_height))
        return
    print("cell_m,sigma_m,window,treetops")
    for cell in (0.5, 1.0):
        for sigma in (0.0, 0.5, 1.0):
            for window in sorted(WINDOWS):
                n = count_treetops(points, a.veg, a.ground, cell, sigma, window, a.min_height)
                print("%.1f,%.1f,%s,%d" % (cell, sigma, window, n))


if __name__ == "__main__":
    main()
