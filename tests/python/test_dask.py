"""gnssray.dask.forecast on a dask.distributed LocalCluster of 2 worker processes against
gnssray.forecast in this process (itself checked against forecast.csv in test_forecast.py):
every variable equal value for value (NaN where NaN), the result chunked points x times, and
a worker that cannot open the map fails the call with its exception and message, in bounded
time (SIGALRM guards against a hang)."""
import os
import signal

import numpy as np
import pytest

from conftest import END, PLAN, START, STEP

distributed = pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def client(gnssray_module):
    # The workers import gnssray from PYTHONPATH, inherited from this process.
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                       silence_logs=40)
    c = distributed.Client(cluster)
    yield c
    c.close()
    cluster.close()


@pytest.fixture
def deadline():
    def fail(*_):
        raise TimeoutError("the Dask call did not finish within 240 s")

    old = signal.signal(signal.SIGALRM, fail)
    signal.alarm(240)
    yield
    signal.alarm(0)
    signal.signal(signal.SIGALRM, old)


def assert_same(whole, parts):
    assert dict(whole.sizes) == dict(parts.sizes)
    assert sorted(whole.data_vars) == sorted(parts.data_vars)
    for name in whole.data_vars:
        a, b = whole[name].values, parts[name].values
        assert a.dtype == b.dtype, name
        assert np.array_equal(a, b, equal_nan=a.dtype.kind == "f"), name
    for name in ("waypoint", "lat_deg", "lon_deg", "alt_m", "time"):
        assert np.array_equal(whole[name].values, parts[name].values), name


def test_dask_plan_equals_single_process(gnssray_module, demo_map_path, client, deadline):
    g = gnssray_module
    import gnssray.dask as gd

    times = g.time_series(START, END, STEP)
    alts = [0, 10, 20, 30, 40]
    whole = g.forecast(g.Map.load(demo_map_path), g.Orbits("nominal:GR"), PLAN, alts, times, systems="GR")
    parts = gd.forecast(demo_map_path, "nominal:GR", PLAN, alts, times, client=client, point_chunk=5, time_chunk=4,
                        systems="GR")
    assert parts.n_usable.chunks == ((5, 5, 2), (5,), (4, 4, 4, 1))
    assert_same(whole, parts)
    # Every worker opened the map at most once, and both took part.
    loads = client.run(lambda: dict(gd._loads))
    assert len(loads) == 2
    assert all(v.get(demo_map_path, 0) <= 1 for v in loads.values()), loads
    assert sum(v.get(demo_map_path, 0) for v in loads.values()) == 2, loads


def test_dask_grid_equals_single_process(gnssray_module, demo_map_path, client, deadline):
    """A grid over the corridor (unordered plan), above ground, chunked unevenly."""
    g = gnssray_module
    import gnssray.dask as gd

    grid = g.Plan.grid(37.0858, -76.3805, 37.0866, -76.3793, 12.0)
    times = g.time_series(START, END, "20min")
    whole = g.forecast(g.Map.load(demo_map_path), g.Orbits("nominal:GR"), grid, [0, 15], times, systems="GR")
    parts = gd.forecast(demo_map_path, ["nominal:GR"], grid, [0, 15], times, client=client, point_chunk=17,
                        time_chunk=3, systems="GR")
    assert len(grid) > 40 and len(parts.n_usable.chunks[0]) > 2
    assert_same(whole, parts)


def test_worker_that_cannot_open_the_map_fails_the_call(gnssray_module, work, client, deadline):
    g = gnssray_module
    import gnssray.dask as gd

    missing = os.path.join(work, "not-on-the-workers.gvx")
    with pytest.raises(g.InputError) as local:
        g.Map.load(missing)
    # The reference is given, so the client never opens the map: only the workers do.
    with pytest.raises(g.InputError) as remote:
        gd.forecast(missing, "nominal:GR", PLAN, [0.0], g.time_series(START, END, STEP), client=client,
                    point_chunk=4, reference_ecef=[1199606.0, -4950979.0, 3825020.0], systems="GR")
    assert str(remote.value) == str(local.value)
    assert missing in str(remote.value)
