"""Forecast sweeps spread over a Dask cluster (dask.distributed; dask-jobqueue for Slurm/PBS).

``gnssray.dask.forecast`` splits a plan or grid into chunks of points x times, runs each chunk
on a worker, and returns one ``xarray.Dataset`` chunked the same way, equal to
``gnssray.forecast`` on the whole sweep value for value: every chunk uses the sky snapshot
reference of the whole sweep (``gnssray.reference_ecef``), and no other number depends on which
points or times share a chunk.

Each worker process opens the map and the orbits once (by path: every worker must be able to
read them) and keeps them for the chunks it runs. A chunk that fails (a worker that cannot open
the map, a time outside the orbits' coverage) fails the call with that worker's exception and
message. See docs/python.md.
"""

from __future__ import annotations

import os
import threading
from typing import Optional, Sequence

import numpy as np

import gnssray

__all__ = ["forecast", "chunk_bounds"]

_cache_lock = threading.Lock()
_maps: dict = {}
_orbits: dict = {}
_loads: dict = {}  # path -> times this process opened it (tests check "once per worker")


def _worker_map(path: Optional[str]):
    """The map at `path`, opened once per worker process (None: open sky)."""
    if path is None:
        return None
    with _cache_lock:
        if path not in _maps:
            _loads[path] = _loads.get(path, 0) + 1
            _maps[path] = gnssray.Map.load(path)
        return _maps[path]


def _worker_orbits(sources: tuple, near):
    """The orbits of `sources`, opened once per worker; `near` (the first time of the chunk that
    opens them) resolves an almanac's week, as the command's first time does."""
    with _cache_lock:
        if sources not in _orbits:
            _orbits[sources] = gnssray.Orbits(list(sources), near=near)
        return _orbits[sources]


def chunk_bounds(n: int, size: int) -> list:
    """[(start, stop), ...] covering range(n) in pieces of at most `size`."""
    if size < 1:
        raise ValueError(f"chunk size: expected at least 1, got {size}")
    return [(s, min(s + size, n)) for s in range(0, n, size)]


def _run_chunk(map_path, orbit_sources, plan, p0, p1, altitudes, gpst_ns, options):
    """One chunk on a worker: numpy arrays of the points [p0, p1) at the chunk's times."""
    m = _worker_map(map_path)
    times = gnssray._datetime64(gpst_ns)
    o = _worker_orbits(orbit_sources, times[0])
    ds = gnssray.forecast(m, o, plan.slice(p0, p1), altitudes, times, **options)
    return {name: ds[name].values for name in ds.data_vars}, dict(ds.attrs)


def forecast(map_path: Optional[os.PathLike], orbit_sources, plan, altitudes, times, *, client=None,
             point_chunk: int = 256, time_chunk: int = 36, threads_per_task: int = 1,
             reference_ecef=None, **options):
    """``gnssray.forecast`` on a Dask cluster.

    map_path: path of the .gvx map every worker can read (None: open sky); orbit_sources: SP3
    paths or "nominal:GR" (as ``gnssray.Orbits``); plan, altitudes, times and ``options``
    (model, systems, mask_deg, altitude_mode, classes, min_usable, hdop_max, weighted) as
    ``gnssray.forecast``. client: a ``dask.distributed.Client`` (default: the current one);
    point_chunk, time_chunk: waypoints and epochs per task; threads_per_task: the engine's threads
    inside a task (1: the workers' processes and threads give the parallelism).

    Returns an ``xarray.Dataset`` equal to ``gnssray.forecast`` on the whole sweep, chunked
    (point_chunk, all altitudes, time_chunk). Raises the first failing chunk's exception.
    """
    import dask.array as da
    import xarray as xr
    from distributed import get_client

    client = client or get_client()
    if isinstance(orbit_sources, (str, os.PathLike)):
        orbit_sources = [orbit_sources]
    orbit_sources = tuple(os.fspath(s) for s in orbit_sources)
    map_path = None if map_path is None else os.fspath(map_path)
    the_plan = gnssray._plan(plan)
    alts = gnssray._altitudes(altitudes)
    gpst = gnssray._gpst_ns("times", times)
    mode = options.get("altitude_mode", "agl")
    if reference_ecef is None:
        # The centre of every receiver of the sweep, as the single-process run computes it. The
        # heights above ground need the map's terrain, so the client reads the map for this only
        # when the altitudes are above ground; the workers read their own copy.
        local_map = gnssray.Map.load(map_path) if (map_path is not None and mode == "agl") else None
        reference_ecef = gnssray.reference_ecef(local_map, the_plan, alts, mode)
        del local_map
    options = dict(options, threads=threads_per_task, reference_ecef=np.asarray(reference_ecef, dtype=np.float64))

    point_chunks = chunk_bounds(len(the_plan), point_chunk)
    time_chunks = chunk_bounds(len(gpst), time_chunk)
    plan_future = client.scatter(the_plan, broadcast=True)
    futures = [
        [
            client.submit(_run_chunk, map_path, orbit_sources, plan_future, p0, p1, alts, gpst[t0:t1], options,
                          pure=False)
            for (t0, t1) in time_chunks
        ]
        for (p0, p1) in point_chunks
    ]
    # gather raises the first failed chunk's exception (the worker's own, with its message).
    results = client.gather(futures)
    attrs = results[0][0][1]
    names = list(results[0][0][0].keys())
    data = {}
    for name in names:
        blocks = [[cell[0][name] for cell in row] for row in results]
        if blocks[0][0].ndim == 3:
            arr = da.block([[[da.from_array(b, chunks=b.shape) for b in row]] for row in blocks])
            data[name] = (("point", "altitude", "time"), arr)
        else:  # per (point, altitude): the same in every time chunk
            arr = da.concatenate([da.from_array(row[0], chunks=row[0].shape) for row in blocks], axis=0)
            data[name] = (("point", "altitude"), arr)
    coords = {
        "waypoint": ("point", the_plan.names),
        "lat_deg": ("point", the_plan.lat_deg),
        "lon_deg": ("point", the_plan.lon_deg),
        "alt_m": ("altitude", np.asarray(alts)),
        "time": ("time", gnssray._datetime64(gpst)),
    }
    return xr.Dataset(data, coords=coords, attrs=attrs)
