#!/usr/bin/env python3
"""Writes the orbit fixtures of tests/data/orbits/ from the shared broadcast files.

No almanac, TLE, RINEX 3 or RINEX 4 navigation file of a day with a shared SP3 is at hand, so
these are written here, from the published layouts, with values taken from the GPS broadcast
records of brdc1820.10n (2010-07-01) and the GLONASS records of brdc0910.09g (2009-04-01): the
truth for them is the SP3 of the same day. Galileo, BeiDou and QZSS records are made-up values of
the size of real ones (their readers are checked field by field). Run from the repository root:
    python3 tests/data/orbits/make_fixtures.py ../shared/data
"""
import math
import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
GM_GPS = 3.986005e14
OMEGA_E = 7.2921151467e-5
GPS_PI = 3.1415926535898


def num(s):
    s = s.strip().replace("D", "E").replace("d", "e")
    return float(s) if s else 0.0


def read_rinex2(path, lines_per_record):
    """(prn, epoch fields, [floats]) per record of a RINEX 2 navigation file."""
    with open(path) as f:
        lines = f.read().splitlines()
    i = next(k for k, l in enumerate(lines) if "END OF HEADER" in l) + 1
    out = []
    while i + lines_per_record <= len(lines):
        head = lines[i]
        prn = int(head[0:2])
        epoch = [int(head[3:5]), int(head[6:8]), int(head[9:11]), int(head[12:14]), int(head[15:17]),
                 float(head[17:22])]
        vals = [num(head[22 + 19 * k:41 + 19 * k]) for k in range(3)]
        for k in range(1, lines_per_record):
            l = lines[i + k].ljust(80)
            vals += [num(l[3 + 19 * j:22 + 19 * j]) for j in range(4)]
        out.append((prn, epoch, vals))
        i += lines_per_record
    return out


def d19(v):
    """A RINEX 3/4 number: 19 columns, 12 decimals, E exponent."""
    return "%19.12E" % v


def rinex3_record(sat, epoch, vals):
    y, mo, d, h, mi, s = epoch
    y = y + 2000 if y < 80 else y + 1900 if y < 100 else y
    out = "%s %04d %02d %02d %02d %02d %02d" % (sat, y, mo, d, h, mi, int(s)) + "".join(d19(v) for v in vals[:3])
    rest = vals[3:]
    for k in range(0, len(rest), 4):
        out += "\n    " + "".join(d19(v) for v in rest[k:k + 4])
    return out + "\n"


# Made-up records (Galileo I/NAV, BeiDou MEO D1 and GEO D2, QZSS LNAV), 2010-07-01 12:00.
GAL = [1.0e-4, 1.0e-12, 0.0, 45, -150.0, 2.9e-9, 2.2183, 1.2e-5, 0.00032, 4.5e-6, 5440.61, 388800.0, 2.3e-7,
       -1.8346, -1.5e-7, 0.9736, 210.0, 0.4671, -5.6e-9, 1.1e-10, 517.0, 1590, 0.0, 3.12, 0.0, 1.0e-9, 1.2e-9,
       388000.0, 0.0, 0.0, 0.0]
BDS_MEO = [2.0e-4, 2.0e-12, 0.0, 1, 55.3, 3.8e-9, -0.4411, 4.4e-6, 0.0011, 1.0e-5, 5282.62, 388786.0, 9.3e-9,
           -2.1184, -2.7e-8, 0.9606, 170.1, 0.9841, -6.6e-9, 4.2e-10, 0.0, 234, 0.0, 2.0, 0.0, 1.0e-9, 1.2e-9,
           388000.0, 1.0, 0.0, 0.0]
BDS_GEO = [3.0e-4, 3.0e-12, 0.0, 1, 301.2, 4.2e-10, 0.4411, -3.2e-6, 0.00054, 1.9e-6, 6493.43, 388786.0, 1.4e-8,
           -3.0213, 3.9e-8, 0.0873, -58.1, 2.3341, 4.1e-9, 1.2e-10, 0.0, 234, 0.0, 2.0, 0.0, 1.0e-9, 1.2e-9,
           388000.0, 1.0, 0.0, 0.0]
QZS = [1.0e-5, 0.0, 0.0, 50, -300.0, 3.0e-9, 1.1, 2.0e-5, 0.075, 3.0e-6, 6493.2, 388800.0, 1.0e-7, 2.1, 2.0e-7,
       0.72, 100.0, -1.5, -2.0e-9, 1.0e-10, 2.0, 1590, 0.0, 2.0, 0.0, 0.0, 50.0, 385000.0, 0.0, 0.0, 0.0]
SBAS = [1.0e-9, 0.0, 388800.0, 40000.0, 0.0, 0.0, 0.0, 5000.0, 0.0, 0.0, 4.0, 1000.0, 0.0, 0.0, 0.0]


def gps_noon(shared):
    recs = read_rinex2(os.path.join(shared, "nav", "brdc1820.10n"), 8)
    return [r for r in recs if r[1][3:6] == [12, 0, 0.0] and r[2][24] == 0.0]


def glonass_noon(shared):
    recs = read_rinex2(os.path.join(shared, "nav", "brdc0910.09g"), 4)
    return [r for r in recs if r[1][3:5] == [11, 45] and r[2][6] == 0.0]


def header3(version, system, comment):
    return ("%9.2f           N: GNSS NAV DATA    %-20sRINEX VERSION / TYPE\n" % (version, system) +
            "%-20s%-20s%-20sPGM / RUN BY / DATE\n" % ("make_fixtures.py", "gnssray tests", "20261224 000000 UTC") +
            "%-60sCOMMENT\n" % comment +
            "%60sEND OF HEADER\n" % "")


def write_rinex3(shared):
    text = header3(3.04, "M", "gnssray test: G, R from IGS brdc files; E, C, J made up")
    for prn, ep, vals in gps_noon(shared)[:4]:
        text += rinex3_record("G%02d" % prn, ep, vals)
    for prn, ep, vals in glonass_noon(shared)[:3]:
        text += rinex3_record("R%02d" % prn, ep, vals)
    text += rinex3_record("E11", [10, 7, 1, 12, 0, 0], GAL)
    text += rinex3_record("C11", [10, 7, 1, 11, 59, 46], BDS_MEO)
    text += rinex3_record("C03", [10, 7, 1, 11, 59, 46], BDS_GEO)
    text += rinex3_record("J01", [10, 7, 1, 12, 0, 0], QZS)
    text += rinex3_record("S20", [10, 7, 1, 12, 0, 0], SBAS)
    with open(os.path.join(HERE, "mixed_304.rnx"), "w") as f:
        f.write(text)


def write_rinex4(shared):
    text = header3(4.01, "M", "gnssray test: the records of mixed_304.rnx as RINEX 4")
    text += "> STO GPS LNAV\n    G01 2010 07 01 12 00 00 GPUT\n     3.888000000000E+05 1.0E-09 0.0 0.0\n"
    text += "> ION GPS LNAV\n    G01 2010 07 01 12 00 00 4.6566128731E-09 1.4901161194E-08-5.9604644775E-08\n"
    text += "   -1.1920928955E-07 8.1920000000E+04 8.1920000000E+04-6.5536000000E+04\n"
    text += "   -5.2428800000E+05 0.0\n"
    text += "> EOP GPS CNVX\n    G01 2010 07 01 12 00 00 1.0E-07 0.0 0.0\n     0.0 1.0E-07 0.0 0.0\n"
    text += "     3.888E+05 0.0 0.0 0.0\n"
    for prn, ep, vals in gps_noon(shared)[:4]:
        text += "> EPH G%02d LNAV\n" % prn + rinex3_record("G%02d" % prn, ep, vals)
    text += "> EPH G%02d CNAV\n" % gps_noon(shared)[0][0] + rinex3_record("G%02d" % gps_noon(shared)[0][0],
                                                                         gps_noon(shared)[0][1],
                                                                         gps_noon(shared)[0][2] + [0.0] * 4)
    for prn, ep, vals in glonass_noon(shared)[:3]:
        # RINEX 4 FDMA: a fifth line (status flags, group delay, URAI, health flags).
        text += "> EPH R%02d FDMA\n" % prn + rinex3_record("R%02d" % prn, ep, vals + [0.0, 0.0, 0.0, 0.0])
    text += "> EPH E11 INAV\n" + rinex3_record("E11", [10, 7, 1, 12, 0, 0], GAL)
    text += "> EPH C11 D1\n" + rinex3_record("C11", [10, 7, 1, 11, 59, 46], BDS_MEO)
    text += "> EPH C03 D2\n" + rinex3_record("C03", [10, 7, 1, 11, 59, 46], BDS_GEO)
    text += "> EPH J01 LNAV\n" + rinex3_record("J01", [10, 7, 1, 12, 0, 0], QZS)
    text += "> EPH S20 SBAS\n" + rinex3_record("S20", [10, 7, 1, 12, 0, 0], SBAS)
    with open(os.path.join(HERE, "mixed_401.rnx"), "w") as f:
        f.write(text)


def almanac_of(vals):
    """Almanac elements (radians) of a GPS broadcast record; deltaN folded into sqrt(A)."""
    a0 = vals[10] ** 2
    n = math.sqrt(GM_GPS / a0 ** 3) + vals[5]
    return {"e": vals[8], "toa": vals[11], "i": vals[15], "omegadot": vals[18], "sqrta": math.sqrt((GM_GPS / n ** 2)
                                                                                                   ** (1 / 3)),
            "omega0": vals[13], "w": vals[17], "m0": vals[6]}


def write_yuma(shared):
    out = ""
    for prn, ep, vals in gps_noon(shared):
        a = almanac_of(vals)
        out += "******** Week 566 almanac for PRN-%02d ********\n" % prn
        out += "ID:                         %02d\n" % prn
        out += "Health:                     000\n"
        out += "Eccentricity:               %.10E\n" % a["e"]
        out += "Time of Applicability(s):  %.4f\n" % a["toa"]
        out += "Orbital Inclination(rad):   %.10f\n" % a["i"]
        out += "Rate of Right Ascen(r/s):  %.10E\n" % a["omegadot"]
        out += "SQRT(A)  (m 1/2):           %.6f\n" % a["sqrta"]
        out += "Right Ascen at Week(rad):  %.10E\n" % a["omega0"]
        out += "Argument of Perigee(rad):   %.9f\n" % a["w"]
        out += "Mean Anom(rad):            %.10E\n" % a["m0"]
        out += "Af0(s):                     %.10E\n" % vals[0]
        out += "Af1(s/s):                   %.10E\n" % vals[1]
        out += "week:                        566\n\n"
    with open(os.path.join(HERE, "brdc1820_noon.yuma"), "w") as f:
        f.write(out)


def write_sem(shared):
    recs = gps_noon(shared)
    out = "%d CURRENT.ALM\n566 388800\n\n" % len(recs)
    for prn, ep, vals in recs:
        a = almanac_of(vals)
        out += "%d\n%d\n0\n" % (prn, prn + 40)
        out += " %.14E %.14E %.14E %.14E\n" % (a["e"], a["i"] / GPS_PI - 0.30, a["omegadot"] / GPS_PI, a["sqrta"])
        out += " %.14E %.14E %.14E\n" % (a["omega0"] / GPS_PI, a["w"] / GPS_PI, a["m0"] / GPS_PI)
        out += " %.14E %.14E\n0\n11\n\n" % (vals[0], vals[1])
    with open(os.path.join(HERE, "brdc1820_noon.sem"), "w") as f:
        f.write(out)


def tle_checksum(line):
    return sum(int(c) if c.isdigit() else 1 if c == "-" else 0 for c in line[:68]) % 10


def gmst_rad(jd_ut1):
    """IAU 1982 GMST (Meeus 12.4) at a Julian date of UT1."""
    d = jd_ut1 - 2451545.0
    t = d / 36525.0
    deg = 280.46061837 + 360.98564736629 * d + 0.000387933 * t * t - t ** 3 / 38710000.0
    return math.radians(deg % 360.0)


def write_tle(shared):
    """TLEs whose mean elements are the broadcast elements at 12:00 GPST (epoch in UTC: GPST - 15 s):
    a planning-grade TLE (SGP4 reads them as mean elements; kilometres from the truth)."""
    out = ""
    epoch_utc_day = 182 + (12 * 3600 - 15) / 86400.0  # 2010-07-01 is day 182
    jd = 2455378.5 + (12 * 3600 - 15) / 86400.0
    for prn, ep, vals in gps_noon(shared):
        n = math.sqrt(GM_GPS / vals[10] ** 6) + vals[5]
        raan = math.degrees((vals[13] - OMEGA_E * vals[11] + gmst_rad(jd)) % (2 * math.pi))
        name = "GPS TEST (PRN %02d)" % prn
        l1 = "1 %05dU 10001A   %02d%012.8f  .00000000  00000-0  00000-0 0  999" % (30000 + prn, 10, epoch_utc_day)
        l2 = "2 %05d %8.4f %8.4f %07d %8.4f %8.4f %11.8f    1" % (
            30000 + prn, math.degrees(vals[15]), raan, round(vals[8] * 1e7), math.degrees(vals[17]) % 360.0,
            math.degrees(vals[6]) % 360.0, n * 86400.0 / (2 * math.pi))
        l1 += str(tle_checksum(l1))
        l2 = l2.ljust(68) + str(tle_checksum(l2.ljust(68)))
        out += name + "\n" + l1 + "\n" + l2 + "\n"
    with open(os.path.join(HERE, "brdc1820_noon.tle"), "w") as f:
        f.write(out)


def write_galileo_xml(shared):
    """The GPS almanac of write_yuma relabelled E (Galileo constants apply on reading)."""
    out = '<?xml version="1.0" encoding="ISO-8859-1"?>\n<signalData>\n <header>\n  <GAL-header>\n'
    out += "   <issueDate>2010-06-30T10:00:00</issueDate>\n  </GAL-header>\n </header>\n <body>\n  <Almanacs>\n"
    for prn, ep, vals in gps_noon(shared)[:8]:
        a = almanac_of(vals)
        out += "   <svAlmanac>\n    <SVID>%d</SVID>\n    <almanac>\n" % prn
        out += "     <aSqRoot>%.9g</aSqRoot>\n     <ecc>%.9g</ecc>\n" % (a["sqrta"] - 5440.588203494177, a["e"])
        out += "     <deltai>%.12g</deltai>\n     <omega0>%.12g</omega0>\n" % (a["i"] / GPS_PI - 56.0 / 180.0,
                                                                               a["omega0"] / GPS_PI)
        out += "     <omegaDot>%.9g</omegaDot>\n     <w>%.12g</w>\n     <m0>%.12g</m0>\n" % (
            a["omegadot"] / GPS_PI, a["w"] / GPS_PI, a["m0"] / GPS_PI)
        out += "     <af0>0</af0>\n     <af1>0</af1>\n     <iod>3</iod>\n     <t0a>388800</t0a>\n"
        out += "     <wna>%d</wna>\n    </almanac>\n" % (1590 % 4)
        out += "    <svINAVSignalStatus>\n     <statusE1B>0</statusE1B>\n     <statusE5b>0</statusE5b>\n"
        out += "    </svINAVSignalStatus>\n   </svAlmanac>\n"
    out += "  </Almanacs>\n </body>\n</signalData>\n"
    with open(os.path.join(HERE, "galileo_test.xml"), "w") as f:
        f.write(out)


if __name__ == "__main__":
    shared = sys.argv[1] if len(sys.argv) > 1 else os.path.join(HERE, "..", "..", "..", "..", "shared", "data")
    write_rinex3(shared)
    write_rinex4(shared)
    write_yuma(shared)
    write_sem(shared)
    write_tle(shared)
    write_galileo_xml(shared)
