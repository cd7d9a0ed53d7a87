#!/usr/bin/env python3
"""The map under the forecast, seen as a user sees it: builds the demo (gnssray synth corridor,
voxelize, forecast along data/demo_corridor_plan.csv), takes a headless-Chromium screenshot of
forecast.html with the markers, path and cells hidden (#markers=0), and reads the pixel under each waypoint
(the page records each marker's page position in data-sx/data-sy). Truth comes from the map
itself, not from the picture: the foliage voxels (gnssray export --csv) and the anchor
(gnssray info --format json). A waypoint with foliage voxels within 0.5 m of its vertical line
must show a canopy colour (within 14 of the page's canopy ramp in RGB, which covers PNG and
browser rounding); one with no foliage voxel within 3 m must not. Also checks the page size.

usage: map_chromium_test.py GNSSRAY PLAN WORKDIR     exit 0 pass, 1 fail, 77 skip (no Chromium)
"""
import csv
import json
import math
import os
import re
import struct
import subprocess
import sys
import zlib

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cdp  # noqa: E402

A, E2 = 6378137.0, 6.69437999014e-3


def run(*cmd):
    r = subprocess.run(list(cmd), stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    if r.returncode != 0:
        raise SystemExit("FAIL: %s exited %d\n%s" % (" ".join(cmd), r.returncode, r.stderr.decode()))
    return r.stdout.decode()


def ecef(lat, lon, h):
    la, lo = math.radians(lat), math.radians(lon)
    n = A / math.sqrt(1 - E2 * math.sin(la) ** 2)
    return ((n + h) * math.cos(la) * math.cos(lo), (n + h) * math.cos(la) * math.sin(lo),
            (n * (1 - E2) + h) * math.sin(la))


def enu_axes(lat, lon):
    la, lo = math.radians(lat), math.radians(lon)
    e = (-math.sin(lo), math.cos(lo), 0.0)
    n = (-math.sin(la) * math.cos(lo), -math.sin(la) * math.sin(lo), math.cos(la))
    u = (math.cos(la) * math.cos(lo), math.cos(la) * math.sin(lo), math.sin(la))
    return e, n, u


def read_png(path):
    """RGB rows of an 8-bit, non-interlaced RGB or RGBA PNG (what Chromium writes)."""
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat = 8, b""
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            w, h, depth, ctype, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert depth == 8 and ctype in (2, 6) and interlace == 0, "unsupported PNG layout"
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    bpp = 3 if ctype == 2 else 4
    raw = zlib.decompress(idat)
    stride = w * bpp
    rows, prev = [], bytearray(stride)
    for y in range(h):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for x in range(stride):
            a = line[x - bpp] if x >= bpp else 0
            b = prev[x]
            c = prev[x - bpp] if x >= bpp else 0
            if f == 1:
                line[x] = (line[x] + a) & 255
            elif f == 2:
                line[x] = (line[x] + b) & 255
            elif f == 3:
                line[x] = (line[x] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(line)
        prev = line
    return w, h, bpp, rows


def ramp_distance(rgb, stops):
    """Smallest RGB distance from a colour to the polyline through the ramp's stops."""
    cols = [tuple(int(s[1][k:k + 2], 16) for k in (1, 3, 5)) for s in stops]
    best = 1e9
    for p, q in zip(cols, cols[1:]):
        d = [q[k] - p[k] for k in range(3)]
        dd = sum(v * v for v in d) or 1
        t = max(0.0, min(1.0, sum((rgb[k] - p[k]) * d[k] for k in range(3)) / dd))
        best = min(best, math.dist(rgb, [p[k] + t * d[k] for k in range(3)]))
    return best


def render(browser, page, fragment, shot, n):
    """The page's DOM and its screenshot (decoded) at one fragment, in the same 1400 x 1000 window
    (one Chromium for every view, cdp.Browser; the query `?view=n` makes each a fresh load)."""
    url = "file://" + os.path.abspath(page) + "?view=%d#%s" % (n, fragment)
    browser.open(url, ready="document.body && document.body.dataset.state && "
                            "document.querySelector('#plan .marker[data-sx]')")
    # The map picture is an SVG image of a data: URL, decoded asynchronously: wait for the decode
    # and two frames before the screenshot.
    browser.evaluate("new Promise(r => { const i = new Image(); i.onload = i.onerror = () => "
                     "requestAnimationFrame(() => requestAnimationFrame(r)); "
                     "i.src = document.getElementById('mapimage').getAttribute('href'); })")
    browser.screenshot(shot)
    return browser.evaluate("document.documentElement.outerHTML"), read_png(shot)


def main():
    exe, plan, work = sys.argv[1:4]
    if not cdp.chromium():
        print("SKIP: no chromium on PATH (Debian package chromium)")
        return 77
    os.makedirs(work, exist_ok=True)
    las, gvx, out = os.path.join(work, "corridor.las"), os.path.join(work, "corridor.gvx"), os.path.join(work, "fc")
    run(exe, "synth", "corridor", "-o", las)
    run(exe, "voxelize", las, "-o", gvx, "--quiet")
    run(exe, "forecast", "--map", gvx, "--orbits", "nominal:GR", "--plan", plan, "--altitudes", "0:40:10", "--agl",
        "--start", "2026-01-01T12:00:00Z", "--end", "2026-01-01T14:00:00Z", "--step", "10min", "--systems", "GR",
        "--quiet", "-o", out)
    page = os.path.join(out, "forecast.html")
    size = os.path.getsize(page)
    print("forecast.html: %d bytes" % size)
    failures = 0
    if size > 20 * 1024 * 1024:
        print("FAIL: page over 20 MB")
        failures += 1

    # Truth from the voxels: foliage voxel centres near each waypoint's vertical line.
    info = json.loads(run(exe, "info", gvx, "--format", "json"))
    anchor, vox = info["anchor_ecef_m"], info["voxel_size_m"]
    foliage_csv = os.path.join(work, "foliage.csv")
    run(exe, "export", gvx, "--layer", "foliage", "--csv", foliage_csv)
    # Foliage voxel centres bucketed in 4 m ECEF cubes; each waypoint looks only at the cubes
    # around its vertical line (from the ground to 40 m above it).
    buckets = {}
    for r in csv.DictReader(open(foliage_csv)):
        c = tuple(anchor[k] + (int(r[key]) + 0.5) * vox for k, key in enumerate("ijk"))
        buckets.setdefault(tuple(int(math.floor(v / 4.0)) for v in c), []).append(c)
    ground = {}
    for r in csv.DictReader(open(os.path.join(out, "forecast.csv"))):
        if r["alt_m"] == "0.00":
            ground[r["waypoint"]] = (float(r["lat_deg"]), float(r["lon_deg"]), float(r["height_m"]))
    truth = {}
    for name, (lat, lon, h) in ground.items():
        o, top = ecef(lat, lon, h), ecef(lat, lon, h + 40)
        e, n, u = enu_axes(lat, lon)
        lo = [int(math.floor((min(o[k], top[k]) - 4) / 4.0)) for k in range(3)]
        hi = [int(math.floor((max(o[k], top[k]) + 4) / 4.0)) for k in range(3)]
        nearest = 1e9
        for bi in range(lo[0], hi[0] + 1):
            for bj in range(lo[1], hi[1] + 1):
                for bk in range(lo[2], hi[2] + 1):
                    for c in buckets.get((bi, bj, bk), ()):
                        d = [c[k] - o[k] for k in range(3)]
                        if sum(d[k] * u[k] for k in range(3)) > 1.0:  # above the ground, not a low return
                            nearest = min(nearest, math.hypot(sum(d[k] * e[k] for k in range(3)),
                                                              sum(d[k] * n[k] for k in range(3))))
        truth[name] = "tree" if nearest <= 0.5 else "clearing" if nearest >= 3.0 else "edge"

    html = open(page, encoding="utf-8").read()
    data = json.loads(re.search(r'<script type="application/json" id="forecast-data">(.*?)</script>', html, re.S)
                      .group(1).replace("<\\/", "</"))
    if "map_image" not in data:
        print("FAIL: the page holds no map image")
        return 1
    canopy, building = data["map_image"]["canopy"]["stops"], data["map_image"]["building"]["stops"]

    names = [wp[0] for wp in data["waypoints"]]
    checked = {"tree": 0, "clearing": 0}
    spans = {}
    # The full view, and zoomed 3 times about the centre (the wheel's own zoom function): the
    # markers must stay over the same ground, and spread 3 times further apart on the screen.
    with cdp.Browser(width=1400, height=1000, webgl=False) as browser:
        views = {zoom: render(browser, page, "markers=0&zoom=%d" % zoom,
                              os.path.join(work, "map_screenshot_zoom%d.png" % zoom), zoom) for zoom in (1, 3)}
    for zoom in (1, 3):
        dom, (w, h, bpp, rows) = views[zoom]
        pos = {}
        for m in re.findall(r'<circle[^>]*class="marker[^"]*"[^>]*>', dom):
            wp = int(re.search(r'data-wp="(\d+)"', m).group(1))
            pos[wp] = tuple(float(re.search(r'data-s%s="([-0-9.]+)"' % a, m).group(1)) for a in "xy")
        spans[zoom] = math.dist(pos[0], pos[len(names) - 1])
        for wp, (sx, sy) in sorted(pos.items()):
            x, y = int(sx), int(sy)
            if not (0 <= x < w and 0 <= y < h):
                continue  # zoomed out of the window
            rgb = tuple(rows[y][x * bpp:x * bpp + 3])
            dc, db = ramp_distance(rgb, canopy), ramp_distance(rgb, building)
            kind = truth[names[wp]]
            ok = {"tree": dc <= 14 and dc < db, "clearing": dc > 14, "edge": True}[kind]
            print("zoom %d %-5s %-8s pixel (%4d, %4d) rgb %s: %.1f from the canopy ramp%s" %
                  (zoom, names[wp], kind, x, y, rgb, dc, "" if ok else "  FAIL"))
            if kind in checked:
                checked[kind] += 1
            failures += 0 if ok else 1
    ratio = spans[3] / spans[1]
    print("first-to-last waypoint on screen: %.1f px, zoomed x3: %.1f px (ratio %.3f)" % (spans[1], spans[3], ratio))
    if abs(ratio - 3) > 0.01:  # positions are printed to 0.1 px over ~250 px
        print("FAIL: zoom 3 should spread the markers 3 times")
        failures += 1
    if checked["tree"] == 0 or checked["clearing"] == 0:
        print("FAIL: the demo should have waypoints both in the trees and in the clearing: %s" % checked)
        failures += 1
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
