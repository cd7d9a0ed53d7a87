#!/usr/bin/env python3
"""Numbers do not move by accident: runs fixed jobs through the gnssray command and compares
every output byte for byte with the files in tests/regression/expected/, which were written by
the same jobs on main before the structural refactor of issue 8 (commit recorded in
expected/README.md). Any difference fails with the first differing line.

usage: regression.py GNSSRAY WORKDIR SHARED_DATA [--write]
  --write   regenerate the expected files (only for a change that is meant to move numbers;
            its commit message must say so, with before/after figures)

Jobs:
  v1      rays through tests/data/map_v1/v1_mixed.gvx, a map in format version 1 (expected:
          what the gnssray that wrote it printed)
  demo    the demo of scripts/demo.sh at a fixed start time: synth corridor, voxelize,
          forecast (nominal GPS+GLONASS), rays and dop at the last waypoint
  autzen  the real-data end-to-end job: autzen_class.las voxelized, forecast over a 25 m grid
          with the WUM final orbits on the exact path (--exact: a grid's shared views are within a
          tolerance, not bit-identical; docs/forecast.md) (skipped when ../shared/data is absent)
"""
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
EXPECTED = os.path.join(HERE, "expected")
REPO = os.path.dirname(os.path.dirname(HERE))


def run(exe, *args):
    r = subprocess.run([exe, *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    if r.returncode != 0:
        raise SystemExit("FAIL: %s exited %d\n%s" % (" ".join([exe, *args]), r.returncode, r.stderr.decode()))
    return r.stdout


def jobs(exe, work, shared):
    """Yields (name, bytes) of every output that must not move."""
    d = os.path.join(work, "demo")
    os.makedirs(d, exist_ok=True)
    start, end = "2026-01-01T12:00:00Z", "2026-01-01T14:00:00Z"
    run(exe, "synth", "corridor", "-o", d + "/corridor.las")
    run(exe, "voxelize", d + "/corridor.las", "-o", d + "/corridor.gvx", "--quiet")
    run(exe, "forecast", "--map", d + "/corridor.gvx", "--orbits", "nominal:GR", "--plan",
        os.path.join(REPO, "data/demo_corridor_plan.csv"), "--altitudes", "0:40:10", "--agl", "--start", start,
        "--end", end, "--step", "10min", "--systems", "GR", "--quiet", "-o", d + "/forecast")
    for f in ("forecast.csv", "summary.csv", "forecast.geojson", "forecast.kml"):
        yield "demo/" + f, open(os.path.join(d, "forecast", f), "rb").read()
    lla = "37.0000900,-76.0002000,10.0"
    with open(os.path.join(d, "forecast", "forecast.csv")) as fc:
        for line in fc:
            p = line.split(",")
            if p[0] == "WP12" and p[3] == "0.00":
                lla = "%s,%s,%s" % (p[1], p[2], p[4])
                break
    yield "demo/rays.csv", run(exe, "rays", "--map", d + "/corridor.gvx", "--orbits", "nominal:GR", "--systems", "GR",
                               "--at", start, "--lla", lla, "--format", "csv")
    yield "demo/rays_itu.csv", run(exe, "rays", "--map", d + "/corridor.gvx", "--orbits", "nominal:GR", "--systems",
                                   "GR", "--at", start, "--lla", lla, "--format", "csv", "--model", "itu-p833")
    yield "demo/dop.csv", run(exe, "dop", "--orbits", "nominal:GR", "--systems", "GR", "--lla", lla, "--start", start,
                              "--end", end, "--step", "10min", "--format", "csv")

    # A map in the old format (version 1), written before the format held N layers and channels.
    v1 = os.path.join(REPO, "tests/data/map_v1/v1_mixed.gvx")
    yield "v1/rays.csv", run(exe, "rays", "--map", v1, "--orbits", "nominal:GR", "--at", "2026-01-01T12:00:00Z",
                             "--lla", "37.0862,-76.3799,1.5", "--format", "csv")

    autzen = os.path.join(shared, "lidar/autzen_class.las")
    wum = os.path.join(shared, "orbits/WUM0MGXFIN_20191020000_01D_15M_ORB.SP3")
    if not (os.path.exists(autzen) and os.path.exists(wum)):
        print("SKIP autzen: %s or %s absent" % (autzen, wum))
        return
    a = os.path.join(work, "autzen")
    os.makedirs(a, exist_ok=True)
    run(exe, "voxelize", autzen, "-o", a + "/autzen.gvx", "--quiet")
    run(exe, "forecast", "--map", a + "/autzen.gvx", "--orbits", wum, "--grid",
        "44.0501,-123.0730,44.0513,-123.0692,25", "--altitudes", "0:30:15", "--agl", "--start",
        "2019-04-12T18:00:00Z", "--end", "2019-04-12T19:00:00Z", "--step", "15min", "--systems", "GRE", "--quiet",
        "--exact", "-o", a + "/out")
    for f in ("forecast.csv", "summary.csv"):
        yield "autzen/" + f, open(os.path.join(a, "out", f), "rb").read()
    yield "autzen/rays.csv", run(exe, "rays", "--map", a + "/autzen.gvx", "--orbits", wum, "--systems", "GRE", "--at",
                                 "2019-04-12T18:30:00Z", "--lla", "44.0507,-123.0711,130", "--format", "csv")


def main():
    exe, work, shared = sys.argv[1:4]
    write = "--write" in sys.argv[4:]
    failures = 0
    compared = 0
    for name, got in jobs(exe, work, shared):
        path = os.path.join(EXPECTED, name)
        if write:
            os.makedirs(os.path.dirname(path), exist_ok=True)
            open(path, "wb").write(got)
            print("wrote %s (%d bytes)" % (path, len(got)))
            continue
        want = open(path, "rb").read()
        compared += 1
        if got == want:
            continue
        failures += 1
        gl, wl = got.decode().splitlines(), want.decode().splitlines()
        for i in range(max(len(gl), len(wl))):
            g = gl[i] if i < len(gl) else "<missing>"
            w = wl[i] if i < len(wl) else "<missing>"
            if g != w:
                print("FAIL %s line %d:\n  expected %s\n  got      %s" % (name, i + 1, w, g))
                break
    print("regression: %d outputs compared byte for byte, %d differ" % (compared, failures))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
