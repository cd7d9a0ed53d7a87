#!/usr/bin/env python3
"""Benchmarks of the Python package (docs/benchmarks.md, "Python package (issue 13)"):

 1. Map.cast of 1 M rays against the C++ raycaster on the same rays and map, both on one
    thread (best of 3): the rays of bench_raycast's first set, from inside the synthetic
    "large" scene (uniform over the 400 m square, 0-40 m above the ground) toward directions
    uniform over the sky above 5 deg elevation. Target: Python within 10 % of C++.
 2. gnssray.dask.forecast of the 24 h grid of bench_forecast --large (99 x 99 at 2 m x 5
    altitudes x 144 times, GPS + GLONASS, voxel-sum) on a LocalCluster of 1 and then 2 worker
    processes (one thread each). Target: 2 workers >= 1.7x faster than 1.

usage (after cmake --build build --target python_bench_helper gnssray_python_stub):
  PYTHONPATH=build/python /opt/gnssray-venv/bin/python bench/python_bench.py \\
      --helper build/bin/python_bench_helper [--work /tmp/gnssray-pybench] [--rays N] [--grid-half M]
      [--times T] [--no-cast] [--no-dask]
"""
import argparse
import math
import os
import subprocess
import sys
import time

import numpy as np

import gnssray

ORIGIN = (37.0861, -76.3799, 0.0)  # defaultSceneOrigin(): the large scene's ENU origin
SHARED = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "..", "shared", "data", "orbits")
WUM = ["WUM0MGXFIN_20191010000_01D_15M_ORB.SP3", "WUM0MGXFIN_20191020000_01D_15M_ORB.SP3"]


def enu_axes(lat_deg, lon_deg):
    la, lo = math.radians(lat_deg), math.radians(lon_deg)
    east = np.array([-math.sin(lo), math.cos(lo), 0.0])
    north = np.array([-math.sin(la) * math.cos(lo), -math.sin(la) * math.sin(lo), math.cos(la)])
    up = np.array([math.cos(la) * math.cos(lo), math.cos(la) * math.sin(lo), math.sin(la)])
    return np.stack([east, north, up])  # rows: ENU unit vectors in ECEF


def random_rays(n, seed=1):
    rng = np.random.default_rng(seed)
    axes = enu_axes(*ORIGIN[:2])
    enu = np.column_stack([rng.uniform(-200, 200, n), rng.uniform(-200, 200, n), rng.uniform(0, 40, n)])
    # Directions uniform over the sky above 5 deg: sin(elevation) uniform in [sin 5 deg, 1].
    s = rng.uniform(math.sin(math.radians(5.0)), 1.0, n)
    az = rng.uniform(0, 2 * math.pi, n)
    c = np.sqrt(1 - s * s)
    d_enu = np.column_stack([c * np.sin(az), c * np.cos(az), s])
    origins = gnssray.geodetic_to_ecef(*ORIGIN) + enu @ axes
    return np.ascontiguousarray(origins), np.ascontiguousarray(d_enu @ axes)


def bench_cast(args, gvx):
    origins, dirs = random_rays(args.rays)
    rays_bin = os.path.join(args.work, "rays.bin")
    with open(rays_bin, "wb") as f:
        f.write(np.uint64(args.rays).tobytes())
        f.write(np.column_stack([origins, dirs, np.full(args.rays, np.inf)]).astype(np.float64).tobytes())
    # Interleaved rounds (C++ then Python, twice), best of 3 runs in each: the machine is shared,
    # so the best wall and CPU times of each side are compared.
    m = gnssray.Map.load(gvx)
    c_wall = c_cpu = py_wall = py_cpu = 0.0
    for _ in range(2):
        out = subprocess.run([args.helper, "cast", gvx, rays_bin, "3"], check=True, capture_output=True,
                             text=True).stdout
        cpp = dict(line.split("=") for line in out.split())
        c_wall, c_cpu = max(c_wall, float(cpp["rays_per_s"])), max(c_cpu, float(cpp["cpu_rays_per_s"]))
        for _ in range(3):
            t0, c0 = time.perf_counter(), time.process_time()
            res = m.cast(origins, dirs, threads=1)
            py_cpu = max(py_cpu, args.rays / (time.process_time() - c0))
            py_wall = max(py_wall, args.rays / (time.perf_counter() - t0))
    crossed = int(res["foliage"]["voxels"].sum() + res["building"]["voxels"].sum())
    assert crossed == int(cpp["voxels_crossed"]), (crossed, cpp["voxels_crossed"])
    print(f"| Map.cast, {args.rays:,} rays, 1 thread | Python {py_wall / 1e6:.3f} M rays/s wall, "
          f"{py_cpu / 1e6:.3f} M rays/s CPU | C++ VoxelRaycaster::cast {c_wall / 1e6:.3f} M rays/s wall, "
          f"{c_cpu / 1e6:.3f} M rays/s CPU | Python / C++: {py_wall / c_wall:.3f} wall, {py_cpu / c_cpu:.3f} CPU |")
    return py_cpu / c_cpu


def bench_dask(args, gvx):
    import distributed

    import gnssray.dask as gd

    files = [os.path.join(SHARED, f) for f in WUM]
    if all(os.path.exists(f) for f in files):
        orbits, start = files, "2019-04-11T14:00:00Z"
    else:
        orbits, start = ["nominal:GR"], "2026-12-12T14:00:00Z"
    times = gnssray.time_series(start, np.datetime_as_string(
        np.datetime64(start[:-1]) + np.timedelta64(600 * (args.times - 1), "s"), unit="s") + "Z", "10min")
    # The grid of bench_forecast --large: the ENU square +-grid_half m at 2 m spacing (north and
    # east offsets turned into degrees on the sphere; the spacing is what matters here).
    h = float(args.grid_half)
    dlat = math.degrees(h / 6371000.0)
    dlon = math.degrees(h / (6371000.0 * math.cos(math.radians(ORIGIN[0]))))
    plan = gnssray.Plan.grid(ORIGIN[0] - dlat, ORIGIN[1] - dlon, ORIGIN[0] + dlat, ORIGIN[1] + dlon, 2.0)
    alts = [0, 10, 20, 30, 40]
    results = {}
    for workers in (1, 2):
        with distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                      dashboard_address=None, silence_logs=40) as cluster, \
                distributed.Client(cluster) as client:
            client.wait_for_workers(workers)
            cpu0 = client.run(time.process_time)
            t0 = time.perf_counter()
            ds = gd.forecast(gvx, orbits, plan, alts, times, client=client, point_chunk=args.point_chunk,
                             time_chunk=36, systems="GR", altitude_mode="ellipsoidal")
            wall = time.perf_counter() - t0
            cpu = {w: c - cpu0[w] for w, c in client.run(time.process_time).items()}
            results[workers] = (wall, ds, cpu)
    n = len(plan) * len(alts) * len(times)
    t1, t2 = results[1][0], results[2][0]
    same = all(np.array_equal(results[1][1][v].values, results[2][1][v].values, equal_nan=True)
               for v in results[1][1].data_vars)
    print(f"| gnssray.dask.forecast, grid {len(plan):,} points x 5 altitudes x {len(times)} times = {n:,} estimates "
          f"({', '.join(os.path.basename(o) for o in orbits)}) | 1 worker: {t1:.1f} s | 2 workers: {t2:.1f} s | "
          f"speed-up {t1 / t2:.2f}x; results identical: {same} |")
    # On a machine whose cores other processes share, the wall-time ratio says little. The
    # workers' CPU seconds say what the split costs: with 2 workers, the whole work (sum) against
    # the busier worker's share is the speed-up two free cores would give.
    c1, c2 = results[1][2], results[2][2]
    print(f"| worker CPU time | 1 worker: {sum(c1.values()):.1f} s | 2 workers: "
          f"{' + '.join(f'{c:.1f}' for c in c2.values())} = {sum(c2.values()):.1f} s | CPU-bound speed-up "
          f"{sum(c1.values()) / max(c2.values()):.2f}x (1-worker CPU / busier worker's CPU) |")
    return t1 / t2


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--helper", required=True, help="build/bin/python_bench_helper")
    p.add_argument("--work", default="/tmp/gnssray-pybench")
    p.add_argument("--rays", type=int, default=1_000_000)
    p.add_argument("--grid-half", type=int, default=99, help="half side of the grid (m); 99 as bench_forecast")
    p.add_argument("--times", type=int, default=144, help="epochs every 10 min (144: 24 h)")
    p.add_argument("--point-chunk", type=int, default=1000, help="waypoints per Dask task")
    p.add_argument("--no-cast", action="store_true")
    p.add_argument("--no-dask", action="store_true")
    args = p.parse_args()
    os.makedirs(args.work, exist_ok=True)
    gvx = os.path.join(args.work, "large.gvx")
    if not os.path.exists(gvx):
        subprocess.run([args.helper, "large-map", gvx], check=True)
    print(f"machine: {os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f} at the start")
    if not args.no_cast:
        bench_cast(args, gvx)
    if not args.no_dask:
        bench_dask(args, gvx)
    print(f"load average {os.getloadavg()[0]:.1f} at the end")


if __name__ == "__main__":
    sys.exit(main())
