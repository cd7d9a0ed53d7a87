"""Map.cast and Map.first_hit against the gnssray command (gnssray rays --format json), the
independent truth: the same receivers and instants, the rays built in Python from gnssray.sky's
apparent satellite positions, as the command builds them (receiver -> apparent ECEF, segment
length the range). Exact agreement is expected: both run the same raycaster on the same
doubles; the comparison is on the command's printed digits (az/el 4 decimals, depths and first
distances 3), counts exactly."""
import json
import os

import numpy as np
import pytest

from conftest import END, PLAN, REPO, START, STEP, run_cli


def fixed(x, decimals):
    """The command's formatFixed: fixed decimals, never a negative zero."""
    s = f"{x:.{decimals}f}"
    return s[1:] if s.startswith("-") and float(s) == 0 else s


def rounded(x, decimals):
    """The number the command's JSON holds for x at that many decimals: the double of its
    formatFixed text (written in nlohmann's shortest form, which reads back the same)."""
    return float(fixed(x, decimals))


@pytest.fixture(scope="module")
def receivers(demo_map_path, work):
    """(lat, lon, height) text of WP1, WP6 and WP12 at 0 and 20 m above ground, read from the
    command's own forecast.csv (heights from the map's terrain)."""
    out = os.path.join(work, "cast_forecast")
    run_cli("forecast", "--map", demo_map_path, "--orbits", "nominal:GR", "--plan", PLAN, "--altitudes", "0,20",
            "--agl", "--start", START, "--end", START, "--step", STEP, "--systems", "GR", "--quiet", "-o", out)
    picked = []
    with open(os.path.join(out, "forecast.csv")) as f:
        next(f)
        for line in f:
            p = line.split(",")
            if p[0] in ("WP1", "WP6", "WP12"):
                picked.append((p[1], p[2], p[4]))
    assert len(picked) == 6
    return picked


def check_rays(g, map_path, lla_text, at):
    """One receiver and instant: gnssray.sky + Map.cast against `gnssray rays --format json`."""
    lat, lon, h = lla_text
    m = g.Map.load(map_path)
    orbits = g.Orbits("nominal:GR")
    truth = json.loads(run_cli("rays", "--map", map_path, "--orbits", "nominal:GR", "--systems", "GR", "--at", at,
                               "--lla", f"{lat},{lon},{h}", "--format", "json"))
    sky = g.sky(orbits, [float(lat), float(lon), float(h)], [at], 5.0, systems="GR")
    up = np.isfinite(sky.elevation_deg.values[0])
    sats = [str(s) for s in sky.sat.values[up]]
    assert sats == [s["sat"] for s in truth["satellites"]], (lla_text, at)
    rx = g.geodetic_to_ecef(float(lat), float(lon), float(h))
    d = sky.apparent_ecef.values[0][up] - rx
    res = m.cast(np.tile(rx, (len(sats), 1)), d, np.linalg.norm(d, axis=1))
    crossed = 0
    for n, s in enumerate(truth["satellites"]):
        assert rounded(sky.azimuth_deg.values[0][up][n], 4) == s["az_deg"]
        assert rounded(sky.elevation_deg.values[0][up][n], 4) == s["el_deg"]
        for layer in ("building", "foliage"):
            t, r = s[layer], res[layer]
            assert int(r["voxels"][n]) == t["voxels"], (s["sat"], layer)
            assert int(r["points"][n]) == t["points"], (s["sat"], layer)
            assert rounded(r["length_m"][n], 3) == t["depth_m"], (s["sat"], layer)
            first = r["first_m"][n]
            assert (t["first_m"] is None) == (not np.isfinite(first))
            if t["first_m"] is not None:
                assert rounded(first, 3) == t["first_m"]
            crossed += t["voxels"]
    return crossed


@pytest.mark.parametrize("at", [START, END])
def test_cast_equals_rays_command_demo(gnssray_module, demo_map_path, receivers, at):
    crossed = sum(check_rays(gnssray_module, demo_map_path, lla, at) for lla in receivers)
    assert crossed > 0, "some rays should cross the corridor's trees"


def test_cast_equals_rays_command_building_and_foliage(gnssray_module):
    """The checked-in map with both roles (tests/data/map_v1, format version 1)."""
    v1 = os.path.join(REPO, "tests", "data", "map_v1", "v1_mixed.gvx")
    for h in ("1.5", "4.0"):
        check_rays(gnssray_module, v1, ("37.0862", "-76.3799", h), START)


def test_first_hit_agrees_with_cast(gnssray_module, demo_map_path):
    """first_hit (the early-exit query) against cast's per-layer first distances on 20,000
    random rays from inside the map: hit exactly when a layer is crossed, at the nearest first
    distance (same plane formula in both: equal to the last bit)."""
    g = gnssray_module
    m = g.Map.load(demo_map_path)
    rng = np.random.default_rng(13)
    anchor, size = m.frame["anchor_ecef"], m.frame["voxel_size_m"]
    n = 20_000
    # Origins within 60 m of the anchor (the corridor's corner), directions over the sphere.
    origins = anchor + rng.uniform(0, 120.0, (n, 3)) * [1, 1, 0.3] + size * 0.37
    dirs = rng.normal(size=(n, 3))
    cast = m.cast(origins, dirs, np.full(n, 200.0))
    hit = m.first_hit(origins, dirs, np.full(n, 200.0))
    crossed = (cast["building"]["voxels"] > 0) | (cast["foliage"]["voxels"] > 0)
    assert crossed.sum() > 1000, "the random rays should cross the corridor's trees"
    assert np.array_equal(hit["hit"].astype(bool), crossed)
    nearest = np.minimum(cast["building"]["first_m"], cast["foliage"]["first_m"])
    assert np.array_equal(hit["distance_m"][crossed], nearest[crossed])
    names = m.layer_names
    for k in np.flatnonzero(crossed)[:200]:
        layer = names[hit["layer"][k]]
        assert cast[layer]["first_m"][k] == nearest[k]


def test_map_metadata(gnssray_module, demo_map_path):
    """The frame, layers and channels the command's `gnssray info --format json` reports."""
    g = gnssray_module
    m = g.Map.load(demo_map_path)
    info = json.loads(run_cli("info", demo_map_path, "--format", "json"))
    layers = m.layers
    assert [l["name"] for l in layers] == list(info["layers"])
    for l in layers:
        t = info["layers"][l["name"]]
        assert (l["role"], l["voxels"]) == (t["role"], t["voxels"])
        assert sorted(l["channels"]) == sorted(c["name"] for c in t["channels"])
        for c in l["channels"].values():
            assert c["values"].shape[0] == l["voxels"] and not c["values"].flags.writeable
    assert m.frame["voxel_size_m"] == info["voxel_size_m"]
    assert [fixed(x, 4) for x in m.frame["anchor_ecef"]] == [fixed(x, 4) for x in info["anchor_ecef_m"]]
