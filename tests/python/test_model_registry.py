"""A signal model defined outside the library (tests/support/foliage_depth_model.cpp), compiled
into a copy of the Python module and of the gnssray command and nowhere else: Python lists it
and forecasts with it, equal to the command's forecast.csv (the truth), bit for bit in every
printed column."""
import os

from test_forecast import command_forecast, csv_rows

from conftest import END, PLAN, START, STEP


def test_the_test_model_is_known(gnssray_module):
    assert "foliage-depth" in gnssray_module.signal_models()


def test_forecast_with_the_test_model_equals_the_command(gnssray_module, demo_map_path, work):
    g = gnssray_module
    spec = "foliage-depth:max=1"
    truth = command_forecast(demo_map_path, os.path.join(work, "forecast_cli_test_model"), "--model", spec)
    ds = g.forecast(g.Map.load(demo_map_path), g.Orbits("nominal:GR"), PLAN, [0, 10, 20, 30, 40],
                    g.time_series(START, END, STEP), model=spec, systems="GR", altitude_mode="agl")
    assert ds.attrs["model"] == spec
    assert list(csv_rows(ds, "GR")) == truth[1:]
    # The corridor's trees matter to this model too: some rays lose their satellite to 1 m of foliage.
    assert int(ds.n_blocked.sum()) > 0
