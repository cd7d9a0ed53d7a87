// Integration: `gnssray sats` on the Wuhan MGEX final orbit of 2019-04-12 against what a u-blox
// ZED-F9P in Dunedin reported in its GSV sentences at the same instants.
//
// GSV numbering (NMEA 4.11 as the F9P writes it): $GP GPS PRN 1-32; $GL GLONASS ids 65-96 =
// slot + 64; $GA Galileo PRN as is; $GB BeiDou PRN as is. Elevation and azimuth are integer
// degrees, so the receiver's rounding alone is up to 0.5 deg; the receiver also uses broadcast
// orbits (metres off the precise orbit, a few millidegrees). Tolerance: 1.5 deg.
#include "gnssray/core/text.hpp"

#include "test_config.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>

using namespace gnssray;

namespace {

struct GsvSat {
  double elDeg;
  double azDeg;
};

std::string runCommand(const std::string& cmd, int& status) {
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(cmd.c_str(), "r"), pclose);
  std::string out;
  std::array<char, 4096> buf{};
  while (pipe && std::fgets(buf.data(), buf.size(), pipe.get())) {
    out += buf.data();
  }
  status = pipe ? pclose(pipe.release()) : -1;
  return out;
}

std::string satName(const std::string& talker, int id) {
  char buf[24];
  if (talker == "GP")
    std::snprintf(buf, sizeof buf, "G%02d", id);
  else if (talker == "GL")
    std::snprintf(buf, sizeof buf, "R%02d", id - 64);
  else if (talker == "GA")
    std::snprintf(buf, sizeof buf, "E%02d", id);
  else if (talker == "GB")
    std::snprintf(buf, sizeof buf, "C%02d", id);
  else
    return "";
  return buf;
}

} // namespace

TEST(NmeaGsv, SatsMatchesUbloxF9pWithin1p5Deg) {
  GNSSRAY_REQUIRE_SHARED("nmea/ublox-zed-f9p-nmea.log");
  GNSSRAY_REQUIRE_SHARED("orbits/WUM0MGXFIN_20191020000_01D_15M_ORB.SP3");
  std::ifstream in(test::sharedData() / "nmea/ublox-zed-f9p-nmea.log");
  std::string line;
  // epoch "hhmmss" -> satellite -> reported direction; the receiver position from GGA.
  std::map<std::string, std::map<std::string, GsvSat>> epochs;
  std::string epoch;
  double lat = 0, lon = 0, h = 0;
  while (std::getline(in, line)) {
    if (line.rfind('$', 0) != 0) continue;
    const auto star = line.find('*');
    const auto f =
        split(std::string_view(line).substr(1, star == std::string::npos ? std::string::npos : star - 1), ',');
    const std::string type(f[0].substr(2));
    const std::string talker(f[0].substr(0, 2));
    if (type == "RMC") {
      epoch = std::string(f[1].substr(0, 6));
    } else if (type == "GGA" && lat == 0.0) {
      // ddmm.mmmmm; height = MSL altitude + geoid separation (ellipsoidal).
      const double la = *parseDouble(f[2]), lo = *parseDouble(f[4]);
      lat = (std::floor(la / 100) + std::fmod(la, 100.0) / 60.0) * (f[3] == "S" ? -1 : 1);
      lon = (std::floor(lo / 100) + std::fmod(lo, 100.0) / 60.0) * (f[5] == "W" ? -1 : 1);
      h = *parseDouble(f[9]) + *parseDouble(f[11]);
    } else if (type == "GSV" && !epoch.empty()) {
      // Groups of four fields after the three header fields; a trailing signal id may follow.
      for (std::size_t i = 4; i + 3 < f.size(); i += 4) {
        const auto id = parseInt(f[i]);
        const auto el = parseDouble(f[i + 1]);
        const auto az = parseDouble(f[i + 2]);
        if (!id || !el || !az) continue;
        const auto name = satName(talker, static_cast<int>(*id));
        if (!name.empty()) epochs[epoch][name] = {*el, *az};
      }
    }
  }
  ASSERT_GT(epochs.size(), 20U);
  ASSERT_NEAR(lat, -45.8776, 1e-3);
  ASSERT_NEAR(lon, 170.5001, 1e-3);

  const std::string sp3 = (test::sharedData() / "orbits/WUM0MGXFIN_20191020000_01D_15M_ORB.SP3").string();
  // Satellites the orbit product carries (its "+" header lines): the receiver also tracks a few
  // that Wuhan's 2019 product leaves out (new BeiDou-3 satellites), which cannot be compared.
  std::string inProduct;
  {
    std::ifstream sp3in(sp3);
    while (std::getline(sp3in, line) && line.rfind("*", 0) != 0) {
      if (line.rfind("+ ", 0) == 0 && line.size() > 9) inProduct += line.substr(9);
    }
  }
  std::size_t notInProduct = 0;
  std::size_t compared = 0;
  double worstEl = 0, worstAz = 0;
  for (const auto& [hms, sats] : epochs) {
    const std::string at = "2019-04-12T" + hms.substr(0, 2) + ":" + hms.substr(2, 2) + ":" + hms.substr(4, 2) + "Z";
    std::ostringstream cmd;
    cmd << GNSSRAY_CLI << " sats --orbits " << sp3 << " --at " << at << " --lla " << formatFixed(lat, 9) << ","
        << formatFixed(lon, 9) << "," << formatFixed(h, 3) << " --mask -5 --format csv";
    int status = 0;
    const auto csv = runCommand(cmd.str(), status);
    ASSERT_EQ(status, 0) << cmd.str() << "\n" << csv;
    std::map<std::string, GsvSat> ours;
    std::istringstream rows(csv);
    std::string row;
    std::getline(rows, row);
    ASSERT_EQ(row, "sat,x_m,y_m,z_m,az_deg,el_deg,range_m");
    while (std::getline(rows, row)) {
      const auto c = split(row, ',');
      ASSERT_EQ(c.size(), 7U) << row;
      ours[std::string(c[0])] = {*parseDouble(c[5]), *parseDouble(c[4])};
    }
    for (const auto& [sat, rep] : sats) {
      const auto it = ours.find(sat);
      if (it == ours.end() && inProduct.find(sat) == std::string::npos) {
        ++notInProduct;
        continue;
      }
      ASSERT_NE(it, ours.end()) << sat << " reported by the receiver at " << at << " is missing from gnssray sats";
      const double dEl = std::abs(it->second.elDeg - rep.elDeg);
      double dAz = std::abs(it->second.azDeg - rep.azDeg);
      dAz = std::min(dAz, 360.0 - dAz);
      EXPECT_LE(dEl, 1.5) << sat << " at " << at;
      EXPECT_LE(dAz, 1.5) << sat << " at " << at << " (el " << rep.elDeg << ")";
      worstEl = std::max(worstEl, dEl);
      worstAz = std::max(worstAz, dAz);
      ++compared;
    }
  }
  std::cout << "compared " << compared << " GSV directions over " << epochs.size() << " epochs (" << notInProduct
            << " reports of satellites absent from the orbit product skipped); worst |d el| " << worstEl
            << " deg, worst |d az| " << worstAz << " deg\n";
  EXPECT_GT(compared, 500U);
}
