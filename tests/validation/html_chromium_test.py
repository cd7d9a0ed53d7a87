#!/usr/bin/env python3
"""Loads validate.html in headless Chromium and checks that the counts its script renders (epochs,
shares within 0/1/2/4, the confusion matrix) equal those recomputed here from validate_epochs.csv
and validate_satellites.csv, and equal validate_summary.csv; that the AUC the page's script computes
from the scores embedded in it equals the summary's; and that the ROC curve is drawn.

usage: html_chromium_test.py OUTDIR      exit 0 pass, 1 fail, 77 skip (no Chromium)
"""
import csv
import os
import re
import shutil
import subprocess
import sys
import tempfile


def chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


def main():
    outdir = sys.argv[1]
    browser = chromium()
    if not browser:
        print("SKIP: no chromium on PATH (Debian package chromium)")
        return 77
    epochs = list(csv.DictReader(open(os.path.join(outdir, "validate_epochs.csv"), newline="")))
    sats = list(csv.DictReader(open(os.path.join(outdir, "validate_satellites.csv"), newline="")))
    summary = {r["key"]: r["value"] for r in csv.DictReader(open(os.path.join(outdir, "validate_summary.csv")))}
    n = len(epochs)
    diffs = [abs(int(r["observed"]) - int(r["predicted"])) for r in epochs]
    expected = {"n-epochs": str(n)}
    for key, lim in (("share-exact", 0), ("share-within-1", 1), ("share-within-2", 2), ("share-within-4", 4)):
        expected[key] = "%.1f %%" % (100.0 * sum(d <= lim for d in diffs) / n)
    conf = {"usable-strong": 0, "usable-weak": 0, "blocked-strong": 0, "blocked-weak": 0}
    for r in sats:
        conf[("usable" if r["predicted_usable"] == "1" else "blocked") + "-" +
             ("strong" if r["observed_strong"] == "1" else "weak")] += 1
    expected.update({k: str(v) for k, v in conf.items()})
    # The summary CSV must say the same.
    failures = 0
    for key, lim in (("share_exact", 0), ("share_within_1", 1), ("share_within_2", 2), ("share_within_4", 4)):
        if abs(float(summary[key]) - sum(d <= lim for d in diffs) / n) > 5e-5:
            print("FAIL: summary %s = %s" % (key, summary[key]))
            failures += 1
    for k, v in conf.items():
        if summary[k.replace("-", "_")] != str(v):
            print("FAIL: summary %s = %s, satellites CSV gives %d" % (k, summary[k.replace("-", "_")], v))
            failures += 1
    with tempfile.TemporaryDirectory() as profile:
        url = "file://" + os.path.abspath(os.path.join(outdir, "validate.html"))
        cmd = [browser, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
               "--disable-background-networking", "--disable-component-update", "--disable-sync",
               "--user-data-dir=" + profile, "--virtual-time-budget=3000", "--dump-dom", url]
        dom = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, timeout=120,
                             check=True).stdout.decode("utf-8", "replace")
    if 'data-rendered="yes"' not in dom:
        print("FAIL: the page's script did not run")
        return 1
    for key, value in expected.items():
        m = re.search(r'id="%s"[^>]*>([^<]*)<' % re.escape(key), dom)
        got = m.group(1) if m else None
        if got != value:
            print("FAIL: %s rendered %r, CSV gives %r" % (key, got, value))
            failures += 1
    # The AUC the page computes from its embedded scores equals the summary's (both 4 decimals).
    m = re.search(r'id="auc"[^>]*>([^<]*)<', dom)
    got = m.group(1) if m else None
    want = summary.get("auc") or "-"
    if got != want:
        print("FAIL: AUC rendered %r, validate_summary.csv gives %r" % (got, want))
        failures += 1
    for svg in ("counts", "cn0", "roc"):
        if 'id="%s"' % svg not in dom:
            print("FAIL: plot %s missing" % svg)
            failures += 1
    if failures:
        return 1
    print("PASS: %d epochs, %d satellite rows; rendered counts equal the CSV" % (n, len(sats)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
