#!/usr/bin/env python3
"""For sampled estimates of a forecast, runs `gnssray rays` at the same point (latitude,
longitude, ellipsoidal height from forecast.csv) and time, and checks that the counts agree
exactly: satellites above the mask, clear, attenuated, blocked, usable.

usage: forecast_vs_rays_test.py GNSSRAY OUTDIR MAP ORBITS... [-- extra rays options]
"""
import csv
import subprocess
import sys


def main():
    exe, outdir, mapfile = sys.argv[1:4]
    rest = sys.argv[4:]
    extra = []
    if "--" in rest:
        i = rest.index("--")
        rest, extra = rest[:i], rest[i + 1:]
    orbits = rest
    rows = list(csv.DictReader(open(outdir + "/forecast.csv", newline="")))
    # A deterministic sample spread over the file: every k-th row, at least 40 rows.
    step = max(1, len(rows) // 40)
    sample = rows[::step]
    mismatches = 0
    for r in sample:
        cmd = [exe, "rays", "--map", mapfile, "--orbits", *orbits, "--at", r["time"],
               "--lla", "%s,%s,%s" % (r["lat_deg"], r["lon_deg"], r["height_m"]), "--format", "csv", *extra]
        out = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, check=False)
        if out.returncode != 0:
            print("FAIL: %s\n%s" % (" ".join(cmd), out.stderr.decode()))
            return 1
        rays = list(csv.DictReader(out.stdout.decode().splitlines()))
        got = {
            "n_above_mask": len(rays),
            "n_clear": sum(x["status"] == "clear" for x in rays),
            "n_attenuated": sum(x["status"] == "attenuated" for x in rays),
            "n_blocked": sum(x["status"] == "blocked" for x in rays),
            "n_usable": sum(x["usable"] == "1" for x in rays),
        }
        for k, v in got.items():
            if int(r[k]) != v:
                mismatches += 1
                print("FAIL: %s %s m %s: forecast %s=%s, rays %d" % (r["waypoint"], r["alt_m"], r["time"], k, r[k], v))
    print("compared %d sampled estimates with gnssray rays: %d mismatches" % (len(sample), mismatches))
    return 1 if mismatches else 0


if __name__ == "__main__":
    sys.exit(main())
