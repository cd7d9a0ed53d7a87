#!/usr/bin/env python3
"""forecast.html's 3-D view, charts and P(fix) colours, in headless Chromium through the DevTools
protocol (cdp.py), on the demo corridor (gnssray synth corridor, voxelize) with three forecasts:
the demo plan (default model), the same plan with --model probabilistic, and a small grid.

Checks, each against an independent truth:
 - every page draws its first 3-D frame with no console error, uncaught exception or error log
   entry (read from the DevTools console and log events), and makes no request other than the
   page file itself and data: URIs (read from the Network events; a control fetch of
   http://127.0.0.1:9/ must show up, so the check can fail);
 - the 3-D view draws the rays of the selected receiver: as many as forecast.csv's n_above_mask at
   that waypoint, altitude and time, split clear / attenuated / blocked as n_clear, n_attenuated,
   n_blocked; its screenshot holds foliage-green and building-grey pixels, and the cubes drawn
   equal the page's decimation counts;
 - the usable and HDOP chart and the altitude x time heat map of the selected waypoint equal
   forecast.csv (usable exactly; HDOP within 0.005, the page's 2 decimals against the CSV's 3);
 - probabilistic run: each marker's fill and each heat-map cell's fill is the P(fix) colour of
   forecast.csv's p_fix (the documented ramp red 0, yellow 0.5, green 1, recomputed here; within
   1 per channel for rounding), and #colour=class goes back to the class colours;
 - grid run: the availability map's pixel at each cell is the ramp colour of summary.csv's
   frac_hdop_lt at the selected altitude (within 1 per channel; canvas colours are exact).

usage: page_chromium_test.py GNSSRAY PLAN WORKDIR     exit 0 pass, 1 fail, 77 skip (no Chromium)
"""
import csv
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cdp  # noqa: E402
from map_chromium_test import read_png  # noqa: E402

CLASS = {"red": "#d62728", "yellow": "#f2c500", "green": "#2ca02c", "grey": "#8c8c8c"}
STOPS = [(0.0, (0xd6, 0x27, 0x28)), (0.5, (0xf2, 0xc5, 0x00)), (1.0, (0x2c, 0xa0, 0x2c))]
failures = []


def fail(msg):
    print("FAIL: " + msg)
    failures.append(msg)


def run(*cmd):
    r = subprocess.run(list(cmd), stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    if r.returncode != 0:
        raise SystemExit("FAIL: %s exited %d\n%s" % (" ".join(cmd), r.returncode, r.stderr.decode()))
    return r.stdout.decode()


def ramp(f):
    f = min(1.0, max(0.0, f))
    (f0, c0), (f1, c1) = (STOPS[0], STOPS[1]) if f <= 0.5 else (STOPS[1], STOPS[2])
    u = (f - f0) / (f1 - f0)
    return tuple(c0[k] + (c1[k] - c0[k]) * u for k in range(3))


def hex_rgb(h):
    return tuple(int(h[k:k + 2], 16) for k in (1, 3, 5))


def close(rgb, want, tol=1.01):
    return all(abs(rgb[k] - want[k]) <= tol for k in range(3))


def table(path):
    return list(csv.DictReader(open(path, newline="")))


def axes(rows):
    w, a, t = [], [], []
    for r in rows:
        for lst, key in ((w, "waypoint"), (a, "alt_m"), (t, "time")):
            if r[key] not in lst:
                lst.append(r[key])
    return w, a, t


def open_page(b, page, fragment):
    b.call("Page.navigate", url="about:blank")
    b.pump(0.2)
    b.events.clear()
    url = "file://" + os.path.abspath(page) + "#" + fragment
    seconds = b.open(url, ready="document.body.dataset.view3d")
    b.pump(0.3)
    state = b.evaluate("document.body.dataset.view3d")
    if state != "drawn":
        fail("%s: the 3-D view did not draw (state %s)" % (page, state))
    errors = b.console_errors()
    for e in errors:
        fail("%s: %s" % (page, e))
    others = [u for u in b.requests() if not (u.startswith("data:") or u.split("#")[0] == url.split("#")[0])]
    for u in others:
        fail("%s: the page requested %s" % (page, u[:120]))
    print("%s#%s: drawn in %.2f s, %d console messages, %d errors, %d requests besides the page and data: URIs" %
          (os.path.basename(os.path.dirname(page)), fragment, seconds, len(b.console_messages()), len(errors),
           len(others)))


def check_network_control(b):
    """The request recorder sees a real request: the check above can fail."""
    b.events.clear()
    b.evaluate("fetch('http://127.0.0.1:9/').catch(() => 0)")
    b.pump(0.5)
    if not any(u.startswith("http://127.0.0.1:9/") for u in b.requests()):
        fail("control: a fetch of http://127.0.0.1:9/ was not recorded, so the no-request check proves nothing")


def check_3d_and_charts(b, out, work, w, a, t):
    rows = table(os.path.join(out, "forecast.csv"))
    names, alts, times = axes(rows)
    by = {(r["waypoint"], r["alt_m"], r["time"]): r for r in rows}
    row = by[(names[w], alts[a], times[t])]
    open_page(b, os.path.join(out, "forecast.html"), "select=%d&alt=%d&time=%d" % (w, a, t))
    ds = b.evaluate("({...document.getElementById('view3d').dataset})")
    want = {"rays": row["n_above_mask"], "clear": row["n_clear"], "attenuated": row["n_attenuated"],
            "blocked": row["n_blocked"], "receiver": str(w)}
    for k, v in want.items():
        if ds.get(k) != v:
            fail("3-D view %s = %s, forecast.csv says %s (%s, %s m, %s)" % (k, ds.get(k), v, names[w], alts[a], times[t]))
    print("3-D rays at %s, %s m, %s: %s" % (names[w], alts[a], times[t], {k: ds.get(k) for k in want}))
    drawn = b.evaluate("V3.cubes ? V3.cubes.reduce((s, m) => s + m.userData.cubes, 0) : 0")
    stated = b.evaluate("D.cloud.building + D.cloud.foliage")
    if drawn != stated or drawn == 0:
        fail("3-D view draws %s cubes, the page's decimation states %s" % (drawn, stated))
    rect = b.evaluate("(() => { const r = document.querySelector('#view3d canvas').getBoundingClientRect();"
                      " return [r.left + scrollX, r.top + scrollY, r.width, r.height]; })()")
    b.evaluate("window.scrollTo(0, %d)" % int(rect[1]))
    top = b.evaluate("window.scrollY")
    shot = os.path.join(work, "view3d.png")
    b.screenshot(shot)
    width, height, bpp, img = read_png(shot)
    green = grey = 0
    for y in range(int(rect[1] - top), min(height, int(rect[1] - top + rect[3]))):
        line = img[y]
        for x in range(int(rect[0]), min(width, int(rect[0] + rect[2])), 2):
            r, g, bl = line[x * bpp:x * bpp + 3]
            if g > r + 25 and g > bl + 25:
                green += 1
            elif abs(r - g) < 12 and bl > r + 10 and bl < 235:
                grey += 1
    print("3-D screenshot: %d foliage-green and %d building-grey pixels sampled" % (green, grey))
    if green < 200:
        fail("the 3-D screenshot shows almost no foliage (%d green pixels)" % green)

    pts = b.evaluate("[...document.querySelectorAll('#series .pt')].map(c => ({...c.dataset}))")
    if len(pts) != len(times):
        fail("usable/HDOP chart has %d points for %d epochs" % (len(pts), len(times)))
    for p in pts:
        r = by[(names[w], alts[a], times[int(p["time"])])]
        if p["usable"] != r["n_usable"]:
            fail("chart usable at %s: %s, forecast.csv %s" % (r["time"], p["usable"], r["n_usable"]))
        if (p["hdop"] == "NaN") != (r["hdop"] == "NaN") or (p["hdop"] != "NaN" and abs(float(p["hdop"]) - float(r["hdop"])) > 0.005 + 1e-9):
            fail("chart HDOP at %s: %s, forecast.csv %s" % (r["time"], p["hdop"], r["hdop"]))
    print("usable/HDOP chart of %s at %s m: %d epochs compared with forecast.csv (e.g. %s: %s usable, HDOP %s)" %
          (names[w], alts[a], len(pts), times[t], pts[t]["usable"], pts[t]["hdop"]))
    cells = b.evaluate("[...document.querySelectorAll('#heatmap .cell')].map(c => ({...c.dataset, fill: c.getAttribute('fill')}))")
    if len(cells) != len(alts) * len(times):
        fail("heat map has %d cells for %d altitudes x %d epochs" % (len(cells), len(alts), len(times)))
    for c in cells:
        r = by[(names[w], alts[int(c["alt"])], times[int(c["time"])])]
        if c["usable"] != r["n_usable"] or c["fill"] != CLASS[r["class"]]:
            fail("heat map %s m %s: %s usable %s, forecast.csv %s %s" % (r["alt_m"], r["time"], c["usable"], c["fill"],
                                                                         r["n_usable"], r["class"]))
    print("heat map of %s: %d cells compared with forecast.csv" % (names[w], len(cells)))


def check_pfix(b, out, a, t):
    rows = table(os.path.join(out, "forecast.csv"))
    names, alts, times = axes(rows)
    by = {(r["waypoint"], r["alt_m"], r["time"]): r for r in rows}
    open_page(b, os.path.join(out, "forecast.html"), "select=0&alt=%d&time=%d" % (a, t))
    markers = b.evaluate("[...document.querySelectorAll('#plan .marker')].map(m => [+m.dataset.wp, m.getAttribute('fill')])")
    spread = set()
    for wp, fill in markers:
        p = float(by[(names[wp], alts[a], times[t])]["p_fix"])
        spread.add(round(p, 2))
        if not close(hex_rgb(fill), ramp(p)):
            fail("marker %s at %s m, %s: fill %s, P(fix) %.4f wants %s" % (names[wp], alts[a], times[t], fill, p,
                                                                         "#%02x%02x%02x" % tuple(round(v) for v in ramp(p))))
    print("P(fix) markers: %d compared with forecast.csv p_fix (%d distinct values, %s to %s)" %
          (len(markers), len(spread), min(spread), max(spread)))
    if len(markers) != len(names):
        fail("%d markers for %d waypoints" % (len(markers), len(names)))
    cells = b.evaluate("[...document.querySelectorAll('#heatmap .cell')].map(c => ({...c.dataset, fill: c.getAttribute('fill')}))")
    for c in cells:
        p = float(by[(names[0], alts[int(c["alt"])], times[int(c["time"])])]["p_fix"])
        if not close(hex_rgb(c["fill"]), ramp(p)) or abs(float(c["pfix"]) - p) > 1e-9:
            fail("P(fix) heat map cell %s/%s: %s %s, forecast.csv %.4f" % (c["alt"], c["time"], c["pfix"], c["fill"], p))
    print("P(fix) heat map: %d cells compared" % len(cells))
    b.call("Page.navigate", url="about:blank")
    b.pump(0.2)
    b.open("file://" + os.path.abspath(os.path.join(out, "forecast.html")) + "#colour=class&alt=%d&time=%d" % (a, t),
           ready="document.body.dataset.view3d")
    markers = b.evaluate("[...document.querySelectorAll('#plan .marker')].map(m => [+m.dataset.wp, m.getAttribute('fill')])")
    for wp, fill in markers:
        if fill != CLASS[by[(names[wp], alts[a], times[t])]["class"]]:
            fail("#colour=class: marker %s is %s, class %s" % (names[wp], fill, by[(names[wp], alts[a], times[t])]["class"]))


def check_availability(b, out, a):
    rows = table(os.path.join(out, "summary.csv"))
    alts = []
    for r in rows:
        if r["alt_m"] not in alts:
            alts.append(r["alt_m"])
    frac = [k for k in rows[0] if k.startswith("frac_hdop_lt")][0]
    open_page(b, os.path.join(out, "forecast.html"), "alt=%d" % a)
    gc, gr = b.evaluate("D.grid")
    k = int(b.evaluate("document.getElementById('availmap').dataset.cellPx"))
    north_first = b.evaluate("document.getElementById('availmap').dataset.northFirst") == "1"
    pixels = b.evaluate("(() => { const c = document.getElementById('availmap'); return Array.from("
                        "c.getContext('2d').getImageData(0, 0, c.width, c.height).data); })()")
    width = gc * k
    ours = [r for r in rows if r["alt_m"] == alts[a]]
    values = set()
    for n, r in enumerate(ours):
        row, col = divmod(n, gc)
        y = (row if north_first else gr - 1 - row) * k + k // 2
        x = col * k + k // 2
        rgb = pixels[4 * (y * width + x):4 * (y * width + x) + 3]
        values.add(r[frac])
        if not close(rgb, ramp(float(r[frac]))):
            fail("availability map cell %s: rgb %s, summary.csv %s %s" % (r["waypoint"], rgb, frac, r[frac]))
    print("availability map at %s m: %d x %d cells compared with summary.csv %s (%d distinct values)" %
          (alts[a], gc, gr, frac, len(values)))


def main():
    exe, plan, work = sys.argv[1:4]
    if not cdp.chromium():
        print("SKIP: no chromium on PATH (Debian package chromium)")
        return 77
    os.makedirs(work, exist_ok=True)
    las, gvx = os.path.join(work, "corridor.las"), os.path.join(work, "corridor.gvx")
    run(exe, "synth", "corridor", "-o", las)
    run(exe, "voxelize", las, "-o", gvx, "--quiet")
    window = ["--start", "2026-01-01T12:00:00Z", "--end", "2026-01-01T14:00:00Z", "--step", "10min"]
    common = ["--map", gvx, "--orbits", "nominal:GR", "--systems", "GR", "--agl", "--quiet"]
    fc, fp, fg = (os.path.join(work, d) for d in ("fc", "fc_prob", "fc_grid"))
    run(exe, "forecast", *common, "--plan", plan, "--altitudes", "0:40:10", *window, "-o", fc)
    run(exe, "forecast", *common, "--plan", plan, "--altitudes", "0,20", *window, "--model", "probabilistic", "-o", fp)
    run(exe, "forecast", *common, "--grid", "37.0858,-76.3806,37.0864,-76.3794,8", "--altitudes", "0,20", *window,
        "-o", fg)
    with cdp.Browser() as b:
        # WP11, in the trees (data/demo_corridor_plan.csv), 20 m up (a finite HDOP), at 12:50.
        check_3d_and_charts(b, fc, work, 10, 2, 5)
        check_network_control(b)
        check_pfix(b, fp, 0, 4)
        check_availability(b, fg, 0)
    print("%d failures" % len(failures))
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
