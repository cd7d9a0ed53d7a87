#!/usr/bin/env python3
"""Writes wettzell_1820.10o: RINEX 2.11 observations of a made-up receiver at Wettzell on
2010-07-01 12:00-12:10 GPST (every minute), for the validate and calibrate CLI cases with the orbit
fixtures of the same day. The satellites and their pseudoranges are those the IGS final orbits
(igs15904.sp3) put above 5 degrees there, through `gnssray sats`; C/N0 is 28 + 22 sin(elevation)
dB-Hz. Run from the repository root:
    python3 tests/data/orbits/make_observations.py build/bin/gnssray ../shared/data/orbits/igs15904.sp3 \
        tests/data/orbits/wettzell_1820.10o
"""
import subprocess, math, sys
exe, sp3, out = sys.argv[1:4]
lat, lon, h = 49.1442, 12.8789, 666.0
a=6378137.0; f=1/298.257223563; e2=f*(2-f)
N=a/math.sqrt(1-e2*math.sin(math.radians(lat))**2)
x=(N+h)*math.cos(math.radians(lat))*math.cos(math.radians(lon)); y=(N+h)*math.cos(math.radians(lat))*math.sin(math.radians(lon)); z=(N*(1-e2)+h)*math.sin(math.radians(lat))
lines=["     2.11           OBSERVATION DATA    G (GPS)             RINEX VERSION / TYPE",
"make_fixtures       gnssray tests       20261224 000000 UTC PGM / RUN BY / DATE",
"C/N0 made up from the IGS elevations".ljust(60)+"COMMENT",
"WTZT                                                        MARKER NAME",
"%14.4f%14.4f%14.4f                  APPROX POSITION XYZ" % (x,y,z),
"     2    C1    S1                                          # / TYPES OF OBSERV",
"  2010     7     1    12     0    0.0000000     GPS         TIME OF FIRST OBS",
"                                                            END OF HEADER"]
for k in range(11):
    t="2010-07-01T12:%02d:00Z"%k
    csv=subprocess.run([exe,"sats","--orbits",sp3,"--at",t,"--lla","%f,%f,%f"%(lat,lon,h),"--format","csv","--time-scale","utc"],capture_output=True,text=True).stdout.splitlines()[1:]
    sats=[(r.split(",")[0], float(r.split(",")[5]), float(r.split(",")[6])) for r in csv if r.startswith("G")]
    ids="".join(s[0] for s in sats)
    lines.append(" 10  7  1 12 %2d  0.0000000  0 %2d%s" % (k, len(sats), ids[:36]))
    for s in sats:
        cn0 = 28.0 + 22.0*math.sin(math.radians(s[1]))
        lines.append("%14.3f  %14.3f  " % (s[2], cn0))
open(out,"w").write("\n".join(lines)+"\n")
