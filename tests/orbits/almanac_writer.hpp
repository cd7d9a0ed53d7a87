#pragma once
// Almanac files written by the tests from broadcast ephemerides, in the published layouts (YUMA
// and SEM as NAVCEN writes them, the GSC's Galileo almanac XML): no real almanac of a day with a
// shared SP3 is at hand, so the elements are taken from the broadcast records of that day and the
// truth is the SP3. The broadcast mean motion correction deltaN is folded into sqrt(A), as an
// almanac's mean motion is sqrt(mu / A^3) alone; the harmonic terms are dropped.
#include "gnssray/orbits/rinex_nav.hpp"

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace gnssray::test {

struct TestAlmanac {
  SatId sat;
  double toaSow = 0.0; ///< seconds of the almanac week
  KeplerElements k;    ///< radians and rad/s
  int health = 0;
};

/// Almanac elements of the broadcast record `r` (toe taken as toa: `r.toe` must be in `week`).
inline TestAlmanac almanacFromBroadcast(const NavRecord& r, double gm = 3.986005e14) {
  TestAlmanac a;
  a.sat = r.sat;
  a.toaSow = r.toe.secondsOfWeek();
  a.k = r.kepler;
  const double a0 = r.kepler.sqrtA * r.kepler.sqrtA;
  const double n = std::sqrt(gm / (a0 * a0 * a0)) + r.kepler.deltaN;
  a.k.sqrtA = std::sqrt(std::cbrt(gm / (n * n)));
  a.k.deltaN = a.k.cuc = a.k.cus = a.k.crc = a.k.crs = a.k.cic = a.k.cis = a.k.iDot = 0.0;
  a.health = r.healthy ? 0 : 63;
  return a;
}

/// YUMA text (NAVCEN layout) of `alms`, week written modulo 1024.
inline std::string writeYuma(const std::vector<TestAlmanac>& alms, int gpsWeek) {
  std::string out;
  char buf[160];
  const int week = gpsWeek % 1024;
  for (const auto& a : alms) {
    std::snprintf(buf, sizeof buf, "******** Week %d almanac for PRN-%02d ********\n", week, a.sat.prn);
    out += buf;
    const auto line = [&](const char* key, const char* fmt, double v) {
      std::snprintf(buf, sizeof buf, fmt, v);
      out += std::string(key) + buf + "\n";
    };
    line("ID:                         ", "%02.0f", a.sat.prn);
    line("Health:                     ", "%03.0f", a.health);
    line("Eccentricity:               ", "%.10E", a.k.eccentricity);
    line("Time of Applicability(s):  ", "%.4f", a.toaSow);
    line("Orbital Inclination(rad):   ", "%.10f", a.k.i0);
    line("Rate of Right Ascen(r/s):  ", "%.10E", a.k.omegaDot);
    line("SQRT(A)  (m 1/2):           ", "%.6f", a.k.sqrtA);
    line("Right Ascen at Week(rad):  ", "%.10E", a.k.omega0);
    line("Argument of Perigee(rad):   ", "%.9f", a.k.omega);
    line("Mean Anom(rad):            ", "%.10E", a.k.m0);
    line("Af0(s):                     ", "%.10E", 0.0);
    line("Af1(s/s):                   ", "%.10E", 0.0);
    line("week:                        ", "%.0f", week);
    out += "\n";
  }
  return out;
}

/// SEM text of `alms` (one toa for all: that of the first), week modulo 1024.
inline std::string writeSem(const std::vector<TestAlmanac>& alms, int gpsWeek) {
  const double pi = 3.1415926535898;
  char buf[200];
  std::snprintf(buf, sizeof buf, "%zu CURRENT.ALM\n%d %.0f\n\n", alms.size(), gpsWeek % 1024, alms.front().toaSow);
  std::string out = buf;
  for (const auto& a : alms) {
    std::snprintf(buf, sizeof buf, "%d\n%d\n0\n", a.sat.prn, a.sat.prn + 40);
    out += buf;
    std::snprintf(buf, sizeof buf, " %.14E %.14E %.14E %.14E\n", a.k.eccentricity, a.k.i0 / pi - 0.30,
                  a.k.omegaDot / pi, a.k.sqrtA);
    out += buf;
    std::snprintf(buf, sizeof buf, " %.14E %.14E %.14E\n", a.k.omega0 / pi, a.k.omega / pi, a.k.m0 / pi);
    out += buf;
    std::snprintf(buf, sizeof buf, " %.14E %.14E\n%d\n11\n\n", 0.0, 0.0, a.health);
    out += buf;
  }
  return out;
}

/// Galileo almanac XML (GSC layout) of `alms`, with an issue date when `issueDate` is not empty.
inline std::string writeGalileoXml(const std::vector<TestAlmanac>& alms, int gpsWeek, const std::string& issueDate) {
  const double pi = 3.1415926535898;
  std::string out = "<?xml version=\"1.0\" encoding=\"ISO-8859-1\"?>\n<signalData>\n <header>\n  <GAL-header>\n";
  if (!issueDate.empty()) {
    out += "   <issueDate>" + issueDate + "</issueDate>\n";
  }
  out += "  </GAL-header>\n </header>\n <body>\n  <Almanacs>\n";
  char buf[400];
  for (const auto& a : alms) {
    std::snprintf(buf, sizeof buf,
                  "   <svAlmanac>\n    <SVID>%d</SVID>\n    <almanac>\n     <aSqRoot>%.9g</aSqRoot>\n"
                  "     <ecc>%.9g</ecc>\n     <deltai>%.12g</deltai>\n     <omega0>%.12g</omega0>\n"
                  "     <omegaDot>%.9g</omegaDot>\n     <w>%.12g</w>\n     <m0>%.12g</m0>\n",
                  a.sat.prn, a.k.sqrtA - 5440.588203494177, a.k.eccentricity, a.k.i0 / pi - 56.0 / 180.0,
                  a.k.omega0 / pi, a.k.omegaDot / pi, a.k.omega / pi, a.k.m0 / pi);
    out += buf;
    std::snprintf(buf, sizeof buf,
                  "     <af0>0</af0>\n     <af1>0</af1>\n     <iod>3</iod>\n     <t0a>%.0f</t0a>\n     <wna>%d</wna>\n"
                  "    </almanac>\n    <svINAVSignalStatus>\n     <statusE1B>%d</statusE1B>\n"
                  "     <statusE5b>0</statusE5b>\n    </svINAVSignalStatus>\n   </svAlmanac>\n",
                  a.toaSow, gpsWeek % 4, a.health ? 1 : 0);
    out += buf;
  }
  return out + "  </Almanacs>\n </body>\n</signalData>\n";
}

} // namespace gnssray::test
