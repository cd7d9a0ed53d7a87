#!/usr/bin/env python3
"""Benchmark of forecast.html (docs/benchmarks.md, "Forecast page"): page size and time to open
(load, then the first frame of the 3-D view) in headless Chromium, for

 1. the demo's page (scripts/demo.sh: gnssray synth corridor, voxelize, forecast along
    data/demo_corridor_plan.csv, 12 waypoints x 5 altitudes x 13 times; 1.3 M foliage voxels);
 2. the page of a 10-million-voxel map: bench_page's NASA-size forecast over the synthetic
    "large" scene (11.5 M occupied 0.5 m voxels).

Targets (issue 15): under 20 MB and under 3 s. Times are measured from the navigation's start
(performance.timeOrigin) in a fresh browser per run, so the start of Chromium's GPU process
(SwiftShader, no GPU here) counts; "first 3-D frame" is the animation frame after the first
render (window.gnssrayFirstFrameMs). Each figure is printed with the 1-minute load average.

usage (after cmake --build build --target gnssray_cli bench_page):
  python3 bench/page_bench.py --gnssray build/bin/gnssray --bench-page build/bin/bench_page \\
      [--work /tmp/gnssray-pagebench] [--runs 3] [--skip-large]
"""
import argparse
import os
import subprocess
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "tests", "forecast"))
import cdp  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def load_average():
    return open("/proc/loadavg").read().split()[0]


def run(*cmd):
    r = subprocess.run(list(cmd), stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    if r.returncode != 0:
        raise SystemExit("%s exited %d\n%s" % (" ".join(cmd), r.returncode, r.stderr.decode()))
    return r.stdout.decode()


def demo_page(gnssray, work):
    las, gvx, out = (os.path.join(work, n) for n in ("corridor.las", "corridor.gvx", "demo"))
    run(gnssray, "synth", "corridor", "-o", las)
    run(gnssray, "voxelize", las, "-o", gvx, "--quiet")
    run(gnssray, "forecast", "--map", gvx, "--orbits", "nominal:GR", "--plan",
        os.path.join(ROOT, "data", "demo_corridor_plan.csv"), "--altitudes", "0:40:10", "--agl",
        "--start", "2026-01-01T12:00:00Z", "--end", "2026-01-01T14:00:00Z", "--step", "10min", "--systems", "GR",
        "--quiet", "-o", out)
    return os.path.join(out, "forecast.html")


def measure(page, runs):
    rows = []
    for _ in range(runs):
        with cdp.Browser() as b:
            b.open("file://" + os.path.abspath(page) + "#select=0", ready="document.body.dataset.view3d", timeout=300)
            state = b.evaluate("document.body.dataset.view3d")
            load = b.evaluate("performance.getEntriesByType('navigation')[0].loadEventEnd")
            frame = b.evaluate("window.gnssrayFirstFrameMs")
            cubes = b.evaluate("V3.cubeCount")
            errors = b.console_errors()
        rows.append((load / 1000.0, (frame or float("nan")) / 1000.0, state, cubes, len(errors), load_average()))
    return rows


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--gnssray", required=True)
    ap.add_argument("--bench-page", required=True)
    ap.add_argument("--work", default="/tmp/gnssray-pagebench")
    ap.add_argument("--runs", type=int, default=3)
    ap.add_argument("--skip-large", action="store_true")
    a = ap.parse_args()
    if not cdp.chromium():
        raise SystemExit("no chromium on PATH")
    os.makedirs(a.work, exist_ok=True)
    pages = [("demo (1.3 M voxels)", demo_page(a.gnssray, a.work))]
    if not a.skip_large:
        print(run(a.bench_page, os.path.join(a.work, "large")).rstrip())
        pages.append(("large scene (11.5 M voxels)", os.path.join(a.work, "large", "forecast.html")))
    print("\n| page | size | load | first 3-D frame | cubes drawn | console errors | load average |")
    print("|---|---|---|---|---|---|---|")
    for name, page in pages:
        size = os.path.getsize(page)
        for load, frame, state, cubes, errors, avg in measure(page, a.runs):
            print("| %s | %.2f MB | %.2f s | %.2f s%s | %s | %d | %s |" %
                  (name, size / 1e6, load, frame, "" if state == "drawn" else " (" + str(state) + ")", cubes, errors,
                   avg))
    return 0


if __name__ == "__main__":
    sys.exit(main())
