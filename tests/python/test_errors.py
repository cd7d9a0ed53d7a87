"""Bad input: wrong array shapes and dtypes raise ValueError naming the argument and the
expected shape; the library's errors arrive as gnssray's exceptions with the command's messages
(the command prints "gnssray CMD: MESSAGE" on stderr, the truth here); long calls release the GIL."""
import subprocess
import threading
import time

import numpy as np
import pytest

from conftest import START, cli_path


@pytest.fixture(scope="module")
def demo(gnssray_module, demo_map_path):
    return gnssray_module.Map.load(demo_map_path)


@pytest.mark.parametrize(
    "origins, directions, needle",
    [
        (np.zeros((4, 2)), np.ones((4, 3)), r"origins_ecef: expected a float64 array of shape \(N, 3\).*got an array of dtype float64 and shape \(4, 2\)"),
        (np.zeros(3), np.ones((1, 3)), r"origins_ecef: expected .*shape \(N, 3\).*shape \(3,\)"),
        (np.zeros((4, 3)), np.ones((5, 3)), r"directions: expected shape \(4, 3\) like origins_ecef, got \(5, 3\)"),
        (np.zeros((4, 3)), np.ones((4, 3), dtype=complex), r"directions: expected a float64 array .*dtype complex128"),
        (np.array([["a", "b", "c"]]), np.ones((1, 3)), r"origins_ecef: expected a float64 array .*dtype <U1"),
    ],
)
def test_bad_ray_arrays(demo, origins, directions, needle):
    with pytest.raises(ValueError, match=needle):
        demo.cast(origins, directions)
    with pytest.raises(ValueError, match=needle):
        demo.first_hit(origins, directions)


def test_bad_max_range_and_other_arrays(gnssray_module, demo):
    g = gnssray_module
    with pytest.raises(ValueError, match=r"max_range_m: expected shape \(2,\) like origins_ecef, got \(3,\)"):
        demo.cast(np.zeros((2, 3)), np.ones((2, 3)), np.ones(3))
    orbits = g.Orbits("nominal:GR")
    with pytest.raises(ValueError, match=r"lla: expected a float64 array of shape \(3,\)"):
        g.sky(orbits, [37.0, -76.0], [START])
    with pytest.raises(ValueError, match=r"times: expected a .*1-D array of datetime64"):
        orbits.positions(np.zeros(3))
    with pytest.raises(ValueError, match=r"plan: expected a float64 array of shape \(N, 2\)"):
        g.forecast(None, orbits, np.zeros((3, 3)), [0.0], [START], altitude_mode="ellipsoidal")
    with pytest.raises(ValueError, match=r"altitudes: expected a float64 array of shape \(A,\)"):
        g.forecast(None, orbits, [[37.0, -76.0]], [[0.0]], [START], altitude_mode="ellipsoidal")


def command_error(*args):
    r = subprocess.run([cli_path(), *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    assert r.returncode != 0
    prefix = f"gnssray {args[0]}: "
    assert r.stderr.startswith(prefix), r.stderr
    return r.stderr[len(prefix):].strip()


def test_input_error_has_the_library_message(gnssray_module, demo_map_path, work):
    g = gnssray_module
    missing = work + "/no-such-map.gvx"
    with pytest.raises(g.InputError) as e:
        g.Map.load(missing)
    assert str(e.value) == command_error("info", missing)
    assert isinstance(e.value, ValueError) and isinstance(e.value, g.Error)
    assert e.value.file == missing
    truncated = work + "/truncated.gvx"
    with open(demo_map_path, "rb") as f, open(truncated, "wb") as out:
        out.write(f.read(100))
    with pytest.raises(g.InputError) as e:
        g.Map.load(truncated)
    assert str(e.value) == command_error("info", truncated)
    assert "truncated" in str(e.value)


def test_configuration_and_processing_errors(gnssray_module):
    g = gnssray_module
    with pytest.raises(g.ConfigurationError) as e:
        g.Orbits("nominal:GX")
    assert isinstance(e.value, ValueError)
    assert str(e.value) == command_error("sats", "--orbits", "nominal:GX", "--at", START, "--lla", "37,-76,0")
    orbits = g.Orbits("nominal:GR")
    with pytest.raises(g.ConfigurationError, match="model"):
        g.forecast(None, orbits, [[37.0, -76.0]], [0.0], [START], model="no-such-model", altitude_mode="ellipsoidal")
    with pytest.raises(g.ProcessingError) as e:
        orbits.positions(["2150-01-01T00:00:00Z"])
    assert not isinstance(e.value, ValueError)
    with pytest.raises(g.InputError, match="terrain"):
        # Above ground needs a terrain model: open sky has none.
        g.forecast(None, orbits, [[37.0, -76.0]], [0.0], [START], altitude_mode="agl")


def ticks_until(event):
    ticks = 0
    while not event.is_set():
        ticks += 1
        time.sleep(0.001)
    return ticks


def test_long_calls_release_the_gil(demo):
    """While one thread casts rays for about half a second, another Python thread keeps running.
    With the GIL held the main thread could not tick (1 ms sleeps) at all until the cast
    returned, except once or twice before the cast enters C++; with it released it ticks up to
    ~500 times. The floor of 10 ticks holds on a loaded machine too (a ratio to the idle tick
    rate once failed at load 12). The number of rays is scaled from a timed first cast, so the
    cast lasts long enough on a fast, idle machine too (200,000 rays once took only 0.16 s)."""
    rng = np.random.default_rng(1)

    def rays(n):
        return demo.frame["anchor_ecef"] + rng.uniform(0, 100, (n, 3)), rng.normal(size=(n, 3))

    probe = 50_000
    t0 = time.perf_counter()
    demo.cast(*rays(probe), threads=1)
    per_ray = max(time.perf_counter() - t0, 1e-6) / probe
    n = int(min(max(200_000, 0.5 / per_ray), 5_000_000))
    origins, dirs = rays(n)
    started, done = threading.Event(), threading.Event()
    spent = []

    def work():
        started.set()
        t0 = time.perf_counter()
        demo.cast(origins, dirs, threads=1)
        spent.append(time.perf_counter() - t0)
        done.set()

    th = threading.Thread(target=work)
    th.start()
    started.wait()
    ticks = ticks_until(done)
    th.join()
    assert spent[0] > 0.2, "the cast should take long enough to measure"
    assert ticks >= 10, (ticks, spent[0])
