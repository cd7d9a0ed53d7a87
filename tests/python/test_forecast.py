"""gnssray.forecast against the gnssray command's forecast.csv on the demo (scripts/demo.sh at
the fixed window of tests/regression): every row and column must read exactly as the command
wrote it once the Dataset's values are printed with the CSV's own formats (coordinates 8
decimals, altitudes 2, heights 3, DOP 3 with NaN, counts as integers, class names)."""
import csv
import os

import numpy as np
import pytest

from conftest import END, PLAN, START, STEP, run_cli


def fixed(x, decimals):
    s = f"{x:.{decimals}f}"
    return s[1:] if s.startswith("-") and float(s) == 0 else s


def dop(x):
    return fixed(x, 3) if np.isfinite(x) else "NaN"


def csv_rows(ds, systems):
    """The Dataset as forecast.csv rows (waypoint, altitude, time order)."""
    names = ds.waypoint.values
    times = [np.datetime_as_string(t, unit="s") + "Z" for t in ds.time.values]
    cls = ("red", "yellow", "green", "grey")
    v = {k: ds[k].values for k in ds.data_vars}
    for p in range(ds.sizes["point"]):
        for a in range(ds.sizes["altitude"]):
            for t in range(ds.sizes["time"]):
                row = [str(names[p]), fixed(ds.lat_deg.values[p], 8), fixed(ds.lon_deg.values[p], 8),
                       fixed(ds.alt_m.values[a], 2), fixed(v["height_m"][p, a], 3), times[t]]
                row += [str(int(v[k][p, a, t])) for k in ("n_above_mask", "n_clear", "n_attenuated", "n_blocked",
                                                          "n_usable")]
                row += [dop(v[k][p, a, t]) for k in ("gdop", "pdop", "hdop", "vdop")]
                row.append(cls[int(v["class"][p, a, t])])
                row += [str(int(v["n_above_" + c][p, a, t])) for c in systems]
                yield row


def command_forecast(map_path, out, *extra):
    run_cli("forecast", "--map", map_path, "--orbits", "nominal:GR", "--plan", PLAN, "--altitudes", "0:40:10",
            "--agl", "--start", START, "--end", END, "--step", STEP, "--systems", "GR", "--quiet", "-o", out, *extra)
    with open(os.path.join(out, "forecast.csv"), newline="") as f:
        return list(csv.reader(f))


def test_forecast_equals_forecast_csv(gnssray_module, demo_map_path, work):
    g = gnssray_module
    truth = command_forecast(demo_map_path, os.path.join(work, "forecast_cli"))
    ds = g.forecast(g.Map.load(demo_map_path), g.Orbits("nominal:GR"), PLAN, [0, 10, 20, 30, 40],
                    g.time_series(START, END, STEP), systems="GR", altitude_mode="agl")
    assert dict(ds.sizes) == {"point": 12, "altitude": 5, "time": 13}
    assert truth[0][:16] == ["waypoint", "lat_deg", "lon_deg", "alt_m", "height_m", "time", "n_above_mask", "n_clear",
                             "n_attenuated", "n_blocked", "n_usable", "gdop", "pdop", "hdop", "vdop", "class"]
    assert truth[0][16:] == ["n_above_G", "n_above_R"]
    rows = list(csv_rows(ds, "GR"))
    assert len(rows) == len(truth) - 1 == 12 * 5 * 13
    for n, (mine, theirs) in enumerate(zip(rows, truth[1:])):
        assert mine == theirs, f"forecast.csv line {n + 2}"
    # The demo is not trivial: some estimates lose satellites to the trees.
    assert int(ds.n_attenuated.sum()) > 0 and int(ds.n_usable.min()) < int(ds.n_usable.max())
    assert ds.attrs["approximate"] == 1


def test_forecast_itu_model_and_times_as_strings(gnssray_module, demo_map_path, work):
    """Another model (itu-p833) and times given as ISO strings: still the command's numbers."""
    g = gnssray_module
    truth = command_forecast(demo_map_path, os.path.join(work, "forecast_cli_itu"), "--model", "itu-p833")
    times = [np.datetime_as_string(t, unit="s") + "Z" for t in g.time_series(START, END, STEP)]
    ds = g.forecast(g.Map.load(demo_map_path), g.Orbits("nominal:GR"), g.Plan.load(PLAN), np.arange(0, 41, 10.0),
                    times, model="itu-p833", systems="GR")
    assert list(csv_rows(ds, "GR")) == truth[1:]


@pytest.mark.parametrize("model", ["skymap", "probabilistic"])
def test_models_that_read_the_map_equal_the_command(gnssray_module, demo_map_path, work, model):
    """Models that need the map prepared (skymap reads the voxels around each receiver, the
    probabilistic model its trees) go through the library's one preparation in Python as in the
    command: the same numbers as its forecast.csv."""
    g = gnssray_module
    truth = command_forecast(demo_map_path, os.path.join(work, "forecast_cli_" + model), "--model", model)
    ds = g.forecast(g.Map.load(demo_map_path), g.Orbits("nominal:GR"), PLAN, [0, 10, 20, 30, 40],
                    g.time_series(START, END, STEP), model=model, systems="GR", altitude_mode="agl")
    rows = list(csv_rows(ds, "GR"))
    # The counts, DOP and class columns (the probabilistic model's DOP distribution follows them).
    assert rows == [row[:len(rows[0])] for row in truth[1:]]


def test_open_sky_without_map(gnssray_module):
    """No map: nothing is blocked; every satellite above the mask is clear and usable."""
    g = gnssray_module
    ds = g.forecast(None, g.Orbits("nominal:GR"), [[37.0861, -76.3799], [37.2, -76.5]], [100.0],
                    g.time_series(START, END, "1h"), altitude_mode="ellipsoidal")
    assert np.array_equal(ds.n_usable.values, ds.n_above_mask.values)
    assert int(ds.n_blocked.sum()) == 0
    assert np.array_equal(ds.n_above_mask.values, ds.n_above_G.values + ds.n_above_R.values)


def test_datetime64_times_are_utc_with_leap_seconds(gnssray_module):
    """datetime64 (UTC, no leap seconds in numpy) converts to the instant the command reads for the
    same ISO text, both ways; across the leap second of 2016-12-31 two UTC readings one second
    apart are two SI seconds apart in GPS Time (IERS Bulletin C 52)."""
    g = gnssray_module
    texts = ["1980-01-06T00:00:00", "1999-12-31T23:59:59", "2016-12-31T23:59:59", "2017-01-01T00:00:00",
             "2026-01-01T12:00:00.250", "2026-07-01T00:00:00.000000001"]
    stamps = np.array(texts, dtype="datetime64[ns]")
    gpst = g._gpst_ns("times", stamps)
    assert list(gpst) == [g._gnssray._parse_time(t + "Z") for t in texts]
    assert np.array_equal(g._datetime64(gpst), stamps)
    assert gpst[3] - gpst[2] == 2_000_000_000
    assert gpst[0] == 0  # the GPS epoch
