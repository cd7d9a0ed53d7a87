#!/usr/bin/env python3
"""Loads forecast.html in headless Chromium, moves the time and altitude sliders (first through
the #alt=..&time=.. link form, then as a user does, each time through the sliders' own input
events), and checks that every rendered marker colour matches the class of that waypoint,
altitude and time in forecast.csv.

usage: html_chromium_test.py OUTDIR      exit 0 pass, 1 fail, 77 skip (no Chromium)
"""
import csv
import itertools
import os
import re
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cdp  # noqa: E402

COLOURS = {"#d62728": "red", "#f2c500": "yellow", "#2ca02c": "green", "#8c8c8c": "grey"}


def render(browser, page, a, t, first):
    """The page's DOM once the sliders reached altitude index a and time index t: the first view
    through a link (#alt=A&time=T, which the page turns into the sliders' own input events), the
    others by moving the sliders as a user does (their value, then an input event). One Chromium
    and one load of the page serve every view (cdp.Browser)."""
    ready = "document.body && document.body.dataset.state === 'alt=%d;time=%d'" % (a, t)
    if first:
        browser.open("file://" + os.path.abspath(page) + "#alt=%d&time=%d" % (a, t), ready=ready)
    else:
        browser.evaluate("(() => { for (const [id, v] of [['time-slider', %d], ['alt-slider', %d]]) { "
                         "const s = document.getElementById(id); s.value = v; "
                         "s.dispatchEvent(new Event('input')); } })()" % (t, a))
        if not browser.evaluate(ready):
            return ""
    return browser.evaluate("document.documentElement.outerHTML")


def main():
    outdir = sys.argv[1]
    if not cdp.chromium():
        print("SKIP: no chromium on PATH (Debian package chromium)")
        return 77
    rows = list(csv.DictReader(open(os.path.join(outdir, "forecast.csv"), newline="")))
    waypoints, alts, times = [], [], []
    for r in rows:
        for lst, key in ((waypoints, "waypoint"), (alts, "alt_m"), (times, "time")):
            if r[key] not in lst:
                lst.append(r[key])
    expected = {(r["waypoint"], r["alt_m"], r["time"]): r["class"] for r in rows}
    # Corners of the slider ranges and a few interior positions.
    a_idx = sorted({0, len(alts) - 1, len(alts) // 2})
    t_idx = sorted({0, len(times) - 1, len(times) // 3, (2 * len(times)) // 3})
    failures = 0
    checked = 0
    with cdp.Browser(webgl=False) as browser:  # the markers are SVG; the 3-D view is page_chromium_test's
        for n, (a, t) in enumerate(itertools.product(a_idx, t_idx)):
            dom = render(browser, os.path.join(outdir, "forecast.html"), a, t, n == 0)
            state = re.search(r'data-state="alt=(\d+);time=(\d+)"', dom)
            if not state or (int(state.group(1)), int(state.group(2))) != (a, t):
                print("FAIL: sliders did not reach alt=%d time=%d (state %s)" % (a, t, state and state.group(0)))
                failures += 1
                continue
            markers = re.findall(r'<circle[^>]*class="marker[^"]*"[^>]*>', dom)
            if len(markers) != len(waypoints):
                print("FAIL: %d markers rendered for %d waypoints" % (len(markers), len(waypoints)))
                failures += 1
                continue
            for m in markers:
                wp = int(re.search(r'data-wp="(\d+)"', m).group(1))
                fill = re.search(r'fill="(#[0-9a-f]{6})"', m).group(1)
                want = expected[(waypoints[wp], alts[a], times[t])]
                got = COLOURS.get(fill, fill)
                checked += 1
                if got != want:
                    failures += 1
                    print("FAIL: %s at %s m, %s: marker %s, forecast.csv %s" % (waypoints[wp], alts[a], times[t], got, want))
    print("checked %d marker colours at %d slider positions: %d mismatches" % (checked, len(a_idx) * len(t_idx), failures))
    return 1 if failures or checked == 0 else 0


if __name__ == "__main__":
    sys.exit(main())
