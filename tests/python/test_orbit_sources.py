"""gnssray.Orbits with the sources of issue 23: two-line elements against the Python sgp4
package (its pure-Python transliteration, sgp4.model, not the C++ code gnssray vendors) rotated
to ECEF with a GMST written here; the accuracy class and age; almanac week resolution."""
import math
import os

import numpy as np
import pytest

import gnssray

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DATA = os.path.join(REPO, "tests", "data", "orbits")
TLE = os.path.join(DATA, "brdc1820_noon.tle")
YUMA = os.path.join(DATA, "brdc1820_noon.yuma")


def gmst_rad(jd_ut1):
    """IAU 1982 GMST (Meeus 1998 eq. 12.4), UT1 taken as UTC, as gnssray does."""
    d = jd_ut1 - 2451545.0
    t = d / 36525.0
    deg = 280.46061837 + 360.98564736629 * d + 0.000387933 * t * t - t ** 3 / 38710000.0
    return math.radians(deg % 360.0)


def test_tle_positions_match_the_python_sgp4_package():
    model = pytest.importorskip("sgp4.model")  # the pure-Python Satrec
    orbits = gnssray.Orbits(TLE)
    with open(TLE) as f:
        lines = f.read().splitlines()
    times = np.array(["2010-07-01T12:00:00", "2010-07-01T18:30:00", "2010-07-02T06:00:00", "2010-07-04T00:00:00"],
                     dtype="datetime64[ns]")
    checked = 0
    for k in range(0, len(lines), 3):
        name, l1, l2 = lines[k], lines[k + 1], lines[k + 2]
        sat = "G%02d" % int(name.split("PRN")[1].strip(" )"))
        ref = model.Satrec.twoline2rv(l1, l2)  # WGS-72, improved mode: gnssray's choice too
        ours = orbits.positions(times, [sat])[:, 0, :]
        for i, t in enumerate(times):
            unix_s = (t - np.datetime64("1970-01-01T00:00:00")) / np.timedelta64(1, "s")
            jd = 2440587.5 + unix_s / 86400.0
            e, r, _ = ref.sgp4(math.floor(jd - 0.5) + 0.5, jd - (math.floor(jd - 0.5) + 0.5))
            assert e == 0
            th = gmst_rad(jd)
            ecef = np.array([math.cos(th) * r[0] + math.sin(th) * r[1], -math.sin(th) * r[0] + math.cos(th) * r[1],
                             r[2]]) * 1e3
            # Two implementations of SGP4 in double precision (and two GMSTs): millimetres; the
            # bound allows for the Julian-date split of the Python call (~1e-6 s: 4 mm).
            assert np.linalg.norm(ours[i] - ecef) < 0.05, (sat, str(t))
            checked += 1
    assert checked == 28 * len(times)


def test_accuracy_class_and_age():
    yuma = gnssray.Orbits(YUMA, near="2010-07-01T12:00:00Z")
    a = yuma.accuracy("2010-07-04T12:00:00Z", "2010-07-04T18:00:00Z")
    assert a["label"] == "almanac 3.0 to 3.3 days old"  # 12:00 UTC is 12:00:15 GPST
    assert not a["approximate"]
    assert a["classes"][0]["class"] == "almanac"
    assert a["classes"][0]["good_for_days"] == 7.0
    stale = yuma.accuracy("2010-07-12T12:00:00Z")
    assert stale["approximate"]
    assert stale["reason"] == "almanac 11.0 days old, beyond the 7 days it is good for"
    assert "almanac 11.0 days old" in stale["description"]
    tle = gnssray.Orbits(TLE).accuracy("2010-07-02T12:00:00Z")
    assert tle["label"] == "TLE 1.0 days old"
    nominal = gnssray.Orbits("nominal:G").accuracy("2026-01-01T00:00:00Z")
    assert nominal["label"] == "nominal" and nominal["approximate"]


def test_almanac_week_follows_near():
    # The fixture writes week 566: near 2010 it is GPS week 1590, near 2030 week 2614.
    first, _ = gnssray.Orbits(YUMA, near="2010-07-01T00:00:00Z").coverage
    later, _ = gnssray.Orbits(YUMA, near="2030-02-01T00:00:00Z").coverage
    assert str(first)[:10] == "2010-04-02"  # toa 2010-07-01 12:00 minus 90 days
    assert (later - first) / np.timedelta64(1, "D") == pytest.approx(1024 * 7, abs=0.01)
