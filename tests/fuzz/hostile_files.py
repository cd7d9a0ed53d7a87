#!/usr/bin/env python3
"""Hostile-file checks on the gnssray command (docs/robustness.md), run as a child process so that
its own peak resident memory and wall time are measured (os.wait4 rusage of that one child).

  hostile_files.py GNSSRAY WORK_DIR SEED_DIR SHARED_DATA_DIR

1. Headers that claim 10^12 points (LAS 1.4, LAZ 1.4), 2^32-1 points (LAS 1.2) or 99999
   satellites (SP3) are refused: exit code 1 within 1 s, peak RSS under 100 MB, and the message
   names the header field. The 1 s and 100 MB are the issue's limits; a correct refusal takes a
   few milliseconds and the RSS of a started gnssray (about 30-60 MB of shared libraries).
2. Random bytes (fixed seeds) given to orbits-info and voxelize: whatever the outcome, stdout and
   stderr hold no control byte other than a line feed, no DEL and no malformed UTF-8 (the
   escaping of core/text.hpp printableMessage).
Files from SHARED_DATA_DIR are skipped with a message when it is absent.
"""
import os
import random
import re
import struct
import subprocess
import sys
import time

GNSSRAY, WORK, SEEDS, SHARED = sys.argv[1:5]
# Under AddressSanitizer (GNSSRAY_SANITIZE=ON passes "sanitized") the shadow memory and the
# instrumentation inflate RSS and time; the limits are checked in the normal build only.
SANITIZED = len(sys.argv) > 5 and sys.argv[5] == "sanitized"
os.makedirs(WORK, exist_ok=True)
failures = []


def run(args):
    """Runs gnssray; returns (exit code, stdout+stderr bytes, wall seconds, peak RSS in MB)."""
    out_path = os.path.join(WORK, "out.txt")
    with open(out_path, "wb") as out:
        start = time.monotonic()
        proc = subprocess.Popen([GNSSRAY] + args, stdout=out, stderr=subprocess.STDOUT)
        _, status, usage = os.wait4(proc.pid, 0)
        wall = time.monotonic() - start
    with open(out_path, "rb") as f:
        text = f.read()
    return os.waitstatus_to_exitcode(status), text, wall, usage.ru_maxrss / 1024.0


def patched(src, name, patches):
    with open(src, "rb") as f:
        data = bytearray(f.read())
    for offset, fmt, value in patches:
        struct.pack_into(fmt, data, offset, value)
    path = os.path.join(WORK, name)
    with open(path, "wb") as f:
        f.write(data)
    return path


def expect_refused(label, args, field):
    code, text, wall, rss = run(args)
    msg = text.decode("utf-8", "replace").strip()
    print(f"{label}: exit {code}, {wall:.3f} s, peak RSS {rss:.1f} MB: {msg[:300]}")
    if code != 1:
        failures.append(f"{label}: exit code {code}, expected 1")
    if wall >= 1.0 and not SANITIZED:
        failures.append(f"{label}: took {wall:.3f} s, limit 1 s")
    if rss >= 100.0 and not SANITIZED:
        failures.append(f"{label}: peak RSS {rss:.1f} MB, limit 100 MB")
    if field not in msg:
        failures.append(f"{label}: message does not name the field '{field}'")


def voxelize(path):
    """The command line that opens a point cloud: voxelize reads the header first."""
    return ["voxelize", path, "-o", os.path.join(WORK, "out.gvx")]


# LAS 1.4 header: legacy count (u32) at byte 107, 64-bit count (u64) at byte 247.
LEGACY, COUNT64 = 107, 247
expect_refused("LAS 1.4 claiming 10^12 points",
               voxelize(patched(os.path.join(SEEDS, "las", "wkt_evlr_v14_f6.las"), "huge14.las",
                                [(LEGACY, "<I", 0), (COUNT64, "<Q", 10**12)])), "number of point records")
expect_refused("LAS 1.0 claiming 2^32-1 points",
               voxelize(patched(os.path.join(SEEDS, "las", "extra_v10_f1.las"), "huge10.las",
                                [(LEGACY, "<I", 2**32 - 1)])), "number of point records")
shared_laz = os.path.join(SHARED, "lidar", "las_with_several_extra_byte_bloc.laz")
shared_las = os.path.join(SHARED, "lidar", "file_with_both_wkt_and_geotiff_vlrs.las")
if os.path.exists(shared_laz):
    expect_refused("LAZ 1.4 claiming 10^12 points",
                   voxelize(patched(shared_laz, "huge14.laz", [(LEGACY, "<I", 0), (COUNT64, "<Q", 10**12)])),
                   "number of point records")
    expect_refused("LAS 1.4 (real file) claiming 10^12 points",
                   voxelize(patched(shared_las, "huge14real.las", [(LEGACY, "<I", 0), (COUNT64, "<Q", 10**12)])),
                   "number of point records")
else:
    print(f"skipped the LAZ case: no {shared_laz}")

sp3 = os.path.join(WORK, "huge.sp3")
with open(sp3, "w") as f:
    f.write("#cP2023  2 19  0  0  0.00000000 9999999 ORBIT IGS14 HLM  IGS\n"
            "## 2250      0.00000000   900.00000000 60000 0.0000000000000\n"
            "+99999   G01  0  0  0  0  0  0  0  0  0  0  0  0  0  0  0  0\n"
            "*  2023  2 19  0  0  0.00000000\n"
            "PG01  -2000.000000  15000.000000  21000.000000      0.000000\n"
            "EOF\n")
expect_refused("SP3 claiming 99999 satellites", ["orbits-info", sp3], "number of satellites")

# Random bytes: nothing unprintable reaches the terminal.
BAD = re.compile(rb"[\x00-\x09\x0b-\x1f\x7f]")
prefixes = [b"", b"#cP", b"#dP2023  2 19  0  0  0.00000000      96 ORBIT IGS14 HLM  IGS\n## ", b"LASF"]
for seed in range(24):
    rng = random.Random(seed)
    body = bytes(rng.randrange(256) for _ in range(rng.choice([16, 200, 3000])))
    prefix = prefixes[seed % len(prefixes)]
    command = "voxelize" if prefix == b"LASF" else "orbits-info"
    path = os.path.join(WORK, f"random{seed}." + ("las" if command == "voxelize" else "sp3"))
    with open(path, "wb") as f:
        f.write(prefix + body)
    code, text, _, _ = run(voxelize(path) if command == "voxelize" else [command, path])
    bad = BAD.search(text)
    try:
        decoded = text.decode("utf-8")
        c1 = re.search("[\u0080-\u009f]", decoded)
    except UnicodeDecodeError as e:
        decoded, c1 = None, e
    if code not in (0, 1) or bad or c1 or decoded is None:
        failures.append(f"{command} on random bytes (seed {seed}): exit {code}, output {text[:200]!r}")
print("orbits-info and voxelize on 24 random files: output checked for control bytes and malformed UTF-8")

if failures:
    print("FAILED:\n  " + "\n  ".join(failures))
    sys.exit(1)
print("all hostile-file checks passed")
