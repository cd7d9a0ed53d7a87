#!/usr/bin/env python3
"""Hostile-file checks on the gnssray command (docs/robustness.md), run as a child process so that
its own peak resident memory and wall time are measured (os.wait4 rusage of that one child).

  hostile_files.py GNSSRAY WORK_DIR SEED_DIR SHARED_DATA_DIR

1. Headers that claim 10^12 points (LAS 1.4, LAZ 1.4), 2^32-1 points (LAS 1.2), 99999
   satellites (SP3), or the most observation types and satellites per epoch that RINEX 2/3 and
   Hatanaka (CRINEX 1.0/3.0) count fields can hold (plain text written here) are refused: exit code 1 within 1 s, peak RSS under 100 MB, and the message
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

# RINEX observation files (the observed command). RINEX has no header field counting epochs and
# its count fields are fixed-width: the largest claims a file can make are 999999 observation
# types (RINEX 2, I6), 999 types per system (RINEX 3, I3) and 999 satellites per epoch (I3).
# Each is refused, naming the field, before anything is sized from it (the Hatanaka decoder
# would otherwise allocate an arc per claimed type for every satellite record).
def write(name, text):
    path = os.path.join(WORK, name)
    with open(path, "w") as f:
        f.write(text)
    return path


def hl(text, label):
    return f"{text:<60}{label}\n"


V2_HEAD = hl("     2.11           OBSERVATION DATA    G (GPS)", "RINEX VERSION / TYPE")
V3_HEAD = hl("     3.04           OBSERVATION DATA    M", "RINEX VERSION / TYPE")
END = hl("", "END OF HEADER")
expect_refused("RINEX 2 claiming 999999 observation types",
               ["observed", write("types2.rnx", V2_HEAD + hl("999999    C1    L1    S1", "# / TYPES OF OBSERV") + END +
                                  " 16  2 13  0  0  0.0000000  0  1G05\n  20000000.000\n")],
               "999999 observation types (# / TYPES OF OBSERV)")
expect_refused("RINEX 2 claiming 999999 observation types, a full line of 9 listed",
               ["observed", write("types2full.rnx", V2_HEAD + hl("999999" + "    S1" * 9, "# / TYPES OF OBSERV") + END)],
               "the header claims 999999 observation types (# / TYPES OF OBSERV) but lists 9")
expect_refused("RINEX 3 claiming 999 observation types",
               ["observed", write("types3.rnx", V3_HEAD + hl("G  999 C1C L1C S1C", "SYS / # / OBS TYPES") + END)],
               "999 observation types for system G (SYS / # / OBS TYPES)")
expect_refused("RINEX 3 epoch claiming 999 satellites",
               ["observed", write("sats3.rnx", V3_HEAD + hl("G    1 S1C", "SYS / # / OBS TYPES") + END +
                                  "> 2021 12 21 00 00  0.0000000  0999\nG01        41.250\n")],
               "number of satellites")
expect_refused("RINEX 2 epoch claiming 999 satellites",
               ["observed", write("sats2.rnx", V2_HEAD + hl("     1    S1", "# / TYPES OF OBSERV") + END +
                                  " 16  2 13  0  0  0.0000000  0999" + "G01" * 12 + "\n")],
               "number of satellites")
CRX1 = (hl("1.0                 COMPACT RINEX FORMAT", "CRINEX VERS   / TYPE") +
        hl("RNX2CRX ver.4.0.7                       28-Dec-21 01:01", "CRINEX PROG / DATE"))
CRX3 = (hl("3.0                 COMPACT RINEX FORMAT", "CRINEX VERS   / TYPE") +
        hl("RNX2CRX ver.4.0.7                       28-Dec-21 01:01", "CRINEX PROG / DATE"))
expect_refused("Hatanaka 1.0 claiming 999999 observation types",
               ["observed", write("types1.crx", CRX1 + V2_HEAD + hl("999999    S1", "# / TYPES OF OBSERV") + END +
                                  "&16  2 13  0  0  0.0000000  0 20G01G02G03G04G05G06G07G08G09G10G11G12G13G14G15G16G17G18G19G20\n\n" +
                                  "3&41250\n" * 20)],
               "999999 observation types (# / TYPES OF OBSERV)")
expect_refused("Hatanaka 3.0 epoch claiming 999 satellites",
               ["observed", write("sats3.crx", CRX3 + V3_HEAD + hl("G    1 S1C", "SYS / # / OBS TYPES") + END +
                                  "> 2021 12 21 00 00  0.0000000  0999      G01\n\n3&41250\n")],
               "number of satellites")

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
