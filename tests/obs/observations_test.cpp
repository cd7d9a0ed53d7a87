// Observation readers against values read by hand from the shared files (each test quotes the
// line), and against small inputs built here for the cases the files lack (checksum failures,
// midnight, Hatanaka, malformed records).
#include "gnssray/core/error.hpp"
#include "gnssray/core/io.hpp"
#include "gnssray/obs/observations.hpp"

#include "support/temp_dir.hpp"
#include "test_config.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>

using namespace gnssray;

namespace {

const SatelliteObservation& sat(const ObservationEpoch& e, const char* id) {
  const auto* s = e.find(*SatId::parse(id));
  if (!s) {
    throw std::runtime_error(std::string("satellite ") + id + " not in the epoch");
  }
  return *s;
}

// The signal strengths are printed with three decimals in RINEX (F14.3): exact in binary to
// better than 1e-9.
constexpr double kExact = 1e-9;

std::string shell(const std::string& cmd) {
  std::unique_ptr<FILE, int (*)(FILE*)> p(popen(cmd.c_str(), "r"), pclose);
  std::string out;
  char buf[4096];
  std::size_t n = 0;
  while (p && (n = fread(buf, 1, sizeof buf, p.get())) > 0) {
    out.append(buf, n);
  }
  return out;
}

} // namespace

TEST(RinexObs, Rinex304Twtf) {
  GNSSRAY_REQUIRE_SHARED("obs/TWTF00TWN_R_20232490000_01D_30S_MO.rnx");
  const auto set = readRinexObservations(test::sharedData() / "obs/TWTF00TWN_R_20232490000_01D_30S_MO.rnx");
  EXPECT_EQ(set.format, "RINEX 3.04");
  EXPECT_EQ(set.marker, "TWTF");
  ASSERT_TRUE(set.positionEcef);
  // "-2994429.2553  4951309.7911  2674497.7430                  APPROX POSITION XYZ"
  EXPECT_NEAR(set.positionEcef->x(), -2994429.2553, 1e-6);
  EXPECT_NEAR(set.positionEcef->z(), 2674497.7430, 1e-6);
  ASSERT_EQ(set.epochs.size(), 5u); // five "> 2023 09 06 00 0x" records
  const auto& e0 = set.epochs[0];
  EXPECT_EQ(formatIso8601Utc(e0.time), "2023-09-05T23:59:42Z"); // 2023-09-06 00:00:00 GPST - 18 s
  // "> 2023 09 06 00 00  0.0000000  0 45": 45 satellites, each with an S value
  EXPECT_EQ(e0.satellites.size(), 45u);
  // "C01  36675141.169 7 190977074.18307        35.617 7        45.500    ... 46.250" (C: C2I L2I D2I S2I C7I ...)
  const auto& c01 = sat(e0, "C01");
  ASSERT_EQ(c01.signals.size(), 2u);
  EXPECT_EQ(c01.signals[0].code, "2I");
  EXPECT_NEAR(c01.signals[0].cn0DbHz, 45.5, kExact);
  EXPECT_EQ(c01.signals[1].code, "7I");
  EXPECT_NEAR(c01.signals[1].cn0DbHz, 46.25, kExact);
  EXPECT_NEAR(*c01.strongestCn0(), 46.25, kExact);
  EXPECT_NEAR(*c01.cn0("7"), 46.25, kExact);
}

TEST(RinexObs, Rinex303PhoneWithFractionalEpochs) {
  GNSSRAY_REQUIRE_SHARED("obs/pixel6.23o");
  const auto set = readRinexObservations(test::sharedData() / "obs/pixel6.23o");
  EXPECT_EQ(set.format, "RINEX 3.03");
  EXPECT_FALSE(set.positionEcef); // no APPROX POSITION XYZ in the header
  ASSERT_EQ(set.epochs.size(), 48u);
  // "> 2023 11 07 23 43 15.0002755  0 19"
  EXPECT_EQ(formatIso8601Utc(set.epochs[0].time, 7), "2023-11-07T23:42:57.0002755Z");
  // "G04  23440243.75725    150559.52625     -3537.65625        29.97225" (S1C 29.972, LLI 2, SSI 5)
  EXPECT_NEAR(*sat(set.epochs[0], "G04").cn0("1C"), 29.972, kExact);
  // "G08 ... 43.95227  21968977.79325 ... 31.83125": S1C 43.952, S5Q 31.831
  EXPECT_NEAR(*sat(set.epochs[0], "G08").cn0("5Q"), 31.831, kExact);
}

TEST(RinexObs, Rinex211UnixCompressed) {
  GNSSRAY_REQUIRE_SHARED("obs/orekit_2016-02-13/badg0440.16o.Z");
  const auto set = readRinexObservations(test::sharedData() / "obs/orekit_2016-02-13/badg0440.16o.Z");
  EXPECT_EQ(set.format, "RINEX 2.11");
  EXPECT_EQ(set.marker, "BADG");
  // " 16  2 13  0  0 30.0000000  0 21G02G13R20..." with the continuation line of 9 more
  ASSERT_FALSE(set.epochs.empty());
  const auto& e0 = set.epochs[0];
  EXPECT_EQ(formatGpst(e0.time), "2016-02-13T00:00:30 GPST");
  EXPECT_EQ(e0.satellites.size(), 21u);
  // G02, types C1 P1 P2 L1 L2 / S1 S2: second line "        44.000          31.750"
  EXPECT_NEAR(*sat(e0, "G02").cn0("1"), 44.0, kExact);
  EXPECT_NEAR(*sat(e0, "G02").cn0("2"), 31.75, kExact);
  // R04 is the 21st satellite, on the continuation line
  EXPECT_TRUE(e0.find(*SatId::parse("R04")));
  // The file runs 00:00:30 to 05:00 h at 30 s (bounds from the header and the station's span).
  EXPECT_GT(set.epochs.size(), 500u);
  // Independent inflation: the system's uncompress (gzip -dc reads .Z) gives the same text.
  const std::string text =
      shell("gzip -dc '" + (test::sharedData() / "obs/orekit_2016-02-13/badg0440.16o.Z").string() + "' 2>/dev/null");
  if (!text.empty()) {
    const auto again = parseRinexObservations(text, "badg");
    EXPECT_EQ(again.epochs.size(), set.epochs.size());
    EXPECT_EQ(formatObservationsCsv(again), formatObservationsCsv(set));
  }
}

TEST(RinexObs, EverySharedObservationFileReads) {
  GNSSRAY_REQUIRE_SHARED("obs");
  int files = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(test::sharedData() / "obs")) {
    if (!entry.is_regular_file()) {
      continue;
    }
    SCOPED_TRACE(entry.path().string());
    const auto set = readObservations(entry.path());
    EXPECT_FALSE(set.epochs.empty());
    std::size_t signals = 0;
    for (const auto& e : set.epochs) {
      for (const auto& s : e.satellites) {
        signals += s.signals.size();
        for (const auto& g : s.signals) {
          EXPECT_GT(g.cn0DbHz, 0.0);
          EXPECT_LT(g.cn0DbHz, 70.0); // no real receiver reports more
        }
      }
    }
    EXPECT_GT(signals, 0u);
    ++files;
  }
  EXPECT_EQ(files, 7);
}

TEST(RinexObs, LzwMatchesGzipOnEveryCompressedFile) {
  GNSSRAY_REQUIRE_SHARED("obs/orekit_2016-02-13");
  for (const auto& entry : std::filesystem::directory_iterator(test::sharedData() / "obs/orekit_2016-02-13")) {
    SCOPED_TRACE(entry.path().string());
    const std::string expected = shell("gzip -dc '" + entry.path().string() + "' 2>/dev/null");
    if (expected.empty()) {
      GTEST_SKIP() << "gzip -dc cannot inflate .Z here";
    }
    std::string data = shell("cat '" + entry.path().string() + "'");
    EXPECT_EQ(uncompressLzw(data, entry.path().string()), expected);
  }
}

TEST(RinexObs, ClearErrors) {
  EXPECT_THROW(parseRinexObservations("", "empty.rnx"), InputError);
  EXPECT_THROW(
      parseRinexObservations("2.0                 COMPACT RINEX FORMAT                    CRINEX VERS   / TYPE\n"
                             "x\nx\n",
                             "a.crx"),
      InputError); // CRINEX 2 was never released
  const std::string header = "     3.04           OBSERVATION DATA    M                   RINEX VERSION / TYPE\n"
                             "G    2 C1C S1C                                              SYS / # / OBS TYPES\n"
                             "                                                            END OF HEADER\n";
  const auto ok = parseRinexObservations(header + "> 2023 09 06 00 00  0.0000000  0  1\n"
                                                  "G05  20000000.000 7        41.250 7\n",
                                         "ok.rnx");
  ASSERT_EQ(ok.epochs.size(), 1u);
  EXPECT_NEAR(*ok.epochs[0].satellites[0].cn0("1C"), 41.25, kExact);
  try {
    parseRinexObservations(header + "> 2023 09 06 00 00  0.0000000  0  2\nG05  20000000.000 7        41.250 7\n",
                           "short.rnx");
    FAIL() << "a truncated epoch must be refused";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 6u);
    EXPECT_NE(std::string(e.what()).find("short.rnx"), std::string::npos);
  }
  EXPECT_THROW(parseRinexObservations(header + "> 2023 09 06 00 00  0.0000000  0  1\nE05  1.0 7\n", "sys.rnx"),
               InputError); // Galileo without observation types
  EXPECT_THROW(parseRinexObservations(header + "> 2023 13 06 00 00  0.0000000  0  1\nG05\n", "date.rnx"), InputError);
  EXPECT_THROW(uncompressLzw(std::string("\x1f\x9d\x90\xff\xff\xff", 6), "bad.Z"), InputError);
}

TEST(Nmea, UbloxF9pGsvEveryTalkerAndSignal) {
  GNSSRAY_REQUIRE_SHARED("nmea/ublox-zed-f9p-nmea.log");
  const auto set = readNmea(test::sharedData() / "nmea/ublox-zed-f9p-nmea.log");
  ASSERT_EQ(set.epochs.size(), 29u); // 29 RMC/GGA/ZDA times 00:39:56 - 00:40:24
  EXPECT_EQ(set.counts.checksumFailures, 0u);
  const auto& e0 = set.epochs[0];
  // "$GNRMC,003956.00,A,...,120419,..." and "$GNZDA" give the date
  EXPECT_EQ(formatIso8601Utc(e0.time), "2019-04-12T00:39:56Z");
  ASSERT_TRUE(e0.fix);
  // "$GNGGA,003956.00,4552.65403,S,17030.00668,E,1,12,0.64,14.2,M,1.8,M,,*56": h = 14.2 + 1.8
  EXPECT_NEAR(e0.fix->latDeg, -(45.0 + 52.65403 / 60.0), 1e-12);
  EXPECT_NEAR(e0.fix->lonDeg, 170.0 + 30.00668 / 60.0, 1e-12);
  EXPECT_NEAR(e0.fix->heightM, 16.0, 1e-12);
  // "$GPGSV,3,1,12,05,06,110,19,10,24,284,34,..." signal 1 (L1 C/A)
  const auto& g10 = sat(e0, "G10");
  EXPECT_EQ(*g10.elevationDeg, 24.0);
  EXPECT_EQ(*g10.azimuthDeg, 284.0);
  EXPECT_EQ(*g10.cn0("1C"), 34.0);
  // "$GPGSV,3,3,12,26,04,276,,27,15,218,29,...,6*65": G27 L2C-L 29, L1 C/A 31
  EXPECT_EQ(*sat(e0, "G27").cn0("2L"), 29.0);
  EXPECT_EQ(*sat(e0, "G27").cn0("1C"), 31.0);
  // "$GLGSV,3,1,10,65,53,144,,66,58,305,32,...,1*7A": id 66 = R02
  EXPECT_EQ(*sat(e0, "R02").cn0("1C"), 32.0);
  // "$GLGSV,3,2,10,...,82,13,214,34,3*7A": R18 on G2 C/A (signal 3)
  EXPECT_EQ(*sat(e0, "R18").cn0("2C"), 34.0);
  // "$GAGSV,3,2,09,12,61,237,31,...,7*7B" and "...12,61,237,35,...,2*79": E12 E1 31, E5b 35
  EXPECT_EQ(*sat(e0, "E12").cn0("1X"), 31.0);
  EXPECT_EQ(*sat(e0, "E12").cn0("7X"), 35.0);
  // "$GBGSV,3,3,10,21,41,301,35,22,82,135,17,1*7E": C21 B1I 35
  EXPECT_EQ(*sat(e0, "C21").cn0("2I"), 35.0);
  // "$GPGSV,...,24,07,045,,1*64": in view, no signal tracked
  EXPECT_TRUE(sat(e0, "G24").signals.empty());
  // "$GNGSA,A,3,13,16,21,15,10,29,27,20,,,,,1.05,0.64,0.83,1*03": G13 used, G24 not
  EXPECT_TRUE(sat(e0, "G13").usedInFix);
  EXPECT_FALSE(sat(e0, "G24").usedInFix);
  ASSERT_TRUE(set.positionEcef);
}

TEST(Nmea, BinaryLineInsideUblox8Log) {
  GNSSRAY_REQUIRE_SHARED("nmea/ublox-8.log");
  const auto set = readNmea(test::sharedData() / "nmea/ublox-8.log");
  EXPECT_EQ(set.counts.binaryLines, 1u); // line 10, a UBX block
  ASSERT_FALSE(set.epochs.empty());
  // "$GNZDA,000941.00,10,01,2017,00,00*70"
  EXPECT_EQ(formatIso8601Utc(set.epochs[0].time), "2017-01-10T00:09:41Z");
  // "$GPGSV,4,1,16,02,05,307,,03,21,174,29,..." (NMEA 4.0: no signal id, so L1 C/A)
  EXPECT_EQ(*sat(set.epochs[0], "G03").cn0("1C"), 29.0);
}

TEST(Nmea, SkytraqBeidouAndSbasNumbers) {
  GNSSRAY_REQUIRE_SHARED("nmea/skytraq-dgps.log");
  const auto set = readNmea(test::sharedData() / "nmea/skytraq-dgps.log");
  ASSERT_GE(set.epochs.size(), 3u);
  // 21:31:21 and 21:31:22 have GGA/RMC/ZDA but no GSV (it comes every third second)
  EXPECT_TRUE(set.epochs[0].satellites.empty());
  ASSERT_TRUE(set.epochs[0].fix);
  const auto& e = set.epochs[2];
  EXPECT_EQ(formatIso8601Utc(e.time), "2016-04-07T21:31:23Z");
  // "$GPGSV,4,2,13,28,39,225,27,51,37,160,31,..." id 51 = SBAS PRN 138 = S38
  EXPECT_EQ(*sat(e, "S38").cn0("1C"), 31.0);
  // "$GPGSV,4,3,13,...,193,08,299,,..." id 193 = QZSS J01, in view
  EXPECT_TRUE(e.find(*SatId::parse("J01")));
  // "$BDGSA,A,3,214,,,..." BeiDou 214 = C14, used in the fix
  EXPECT_TRUE(sat(e, "C14").usedInFix);
}

TEST(Nmea, EverySharedLogReads) {
  GNSSRAY_REQUIRE_SHARED("nmea");
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(test::sharedData() / "nmea")) {
    SCOPED_TRACE(entry.path().string());
    const auto set = readObservations(entry.path());
    EXPECT_EQ(set.format, "NMEA");
    EXPECT_FALSE(set.epochs.empty());
    ++files;
  }
  EXPECT_EQ(files, 6);
}

namespace {
std::string withChecksum(const std::string& body) {
  unsigned sum = 0;
  for (char c : body) {
    sum ^= static_cast<unsigned char>(c);
  }
  char tail[8];
  std::snprintf(tail, sizeof tail, "*%02X", sum);
  return "$" + body + tail + "\r\n";
}
} // namespace

TEST(Nmea, MidnightChecksumsAndGarbage) {
  std::string log;
  log += withChecksum("GPRMC,235959.00,A,4552.65403,S,17030.00668,E,0.0,,311223,,,A");
  log += withChecksum("GPGSV,1,1,01,05,40,100,41");
  log += "random text that is no sentence\n";
  log += withChecksum("GPGGA,000000.00,4552.65403,S,17030.00668,E,1,12,0.64,14.2,M,1.8,M,,");
  log += withChecksum("GPGSV,1,1,01,05,40,100,42");
  std::string bad = withChecksum("GPGSV,1,1,01,05,40,100,99");
  bad[bad.size() - 3] = bad[bad.size() - 3] == '0' ? '1' : '0';
  log += bad;
  log += std::string("\xb5\x62\x01\x07\x5c\x00", 6) + "\n";
  log += "NMEA," + withChecksum("GPGGA,000001.00,4552.65403,S,17030.00668,E,1,12,0.64,14.2,M,1.8,M,,").substr(0, 71) +
         ",1699400577561\n"; // wrapped in a CSV line: "$" + 67 characters + "*hh", then more CSV
  const auto set = parseNmea(log, "synthetic.nmea");
  ASSERT_EQ(set.epochs.size(), 3u);
  EXPECT_EQ(formatIso8601Utc(set.epochs[0].time), "2023-12-31T23:59:59Z");
  EXPECT_EQ(formatIso8601Utc(set.epochs[1].time), "2024-01-01T00:00:00Z"); // rolled past midnight and New Year
  EXPECT_EQ(formatIso8601Utc(set.epochs[2].time), "2024-01-01T00:00:01Z");
  EXPECT_EQ(*set.epochs[1].satellites[0].cn0("1C"), 42.0); // the bad-checksum 99 was not taken
  EXPECT_EQ(set.counts.checksumFailures, 1u);
  EXPECT_EQ(set.counts.garbageLines, 1u);
  EXPECT_EQ(set.counts.binaryLines, 1u);
  EXPECT_THROW(parseNmea("nothing here\n", "empty.nmea"), InputError);
}

TEST(Nmea, SatelliteNumbersAndSignalIds) {
  EXPECT_EQ(nmeaSatellite("GL", 88)->str(), "R24");
  EXPECT_EQ(nmeaSatellite("GN", 301)->str(), "E01");
  EXPECT_EQ(nmeaSatellite("BD", 214)->str(), "C14");
  EXPECT_EQ(nmeaSatellite("GP", 33)->str(), "S20"); // PRN 120
  EXPECT_FALSE(nmeaSatellite("GP", 500));
  EXPECT_EQ(nmeaSignalCode('G', 6), "2L");
  EXPECT_EQ(nmeaSignalCode('C', 11), "7I");
  EXPECT_EQ(nmeaSignalCode('E', 0), "1X");
  EXPECT_EQ(nmeaSignalCode('G', 15), "");
}

// Hatanaka decoding. The rules (text differences of epoch lines and flags, arcs "M&v" of
// differences whose order grows 1, 2, ... up to M) were checked by hand on a real pair, ACOR
// 2021-12-21 as .crx and .rnx: G01 S1C "3&38300", then "3350", "-5700" gives 38.300, 41.650,
// 39.300, as the .rnx says; C05 C7I "3&40593342420", "-63320", "180", "700" gives
// 40593153.700 at the fourth epoch, as the .rnx says. The files below are made for the test,
// with values worked out by hand in the comments.
TEST(RinexObs, HatanakaCrinex3) {
  const std::string crx =
      "3.0                 COMPACT RINEX FORMAT                    CRINEX VERS   / TYPE\n"
      "RNX2CRX ver.4.0.7                       28-Dec-21 01:01     CRINEX PROG / DATE\n"
      "     3.04           OBSERVATION DATA    M                   RINEX VERSION / TYPE\n"
      "G    3 C1C L1C S1C                                          SYS / # / OBS TYPES\n"
      "E    2 C1C S1C                                              SYS / # / OBS TYPES\n"
      "                                                            END OF HEADER\n"
      "> 2021 12 21 00 00  0.0000000  0  2      G01E05\n"
      "\n"
      "3&24600158420 3&129274705784 3&38300 &&06&&\n" // S1C 38.300
      "3&27688711320 3&40600\n"                       // S1C 40.600
      "                   3\n"                        // 00:00:30
      "\n"
      "-20627820 -108402133 3350\n" // 38300 + 3350 = 41650
      "-15641980 -300\n"            // 40600 - 300 = 40300
      "                 1 &\n"      // 00:01:00
      "\n"
      "23060 122143 -5700\n"   // second order: 3350 - 5700 = -2350, 41650 - 2350 = 39300
      "100\n"                  // S1C absent: E05 has no signal strength this epoch
      "                   3\n" // 00:01:30
      "\n"
      "1040 5783 8350\n" // third order: -5700 + 8350 = 2650, -2350 + 2650 = 300, 39300 + 300 = 39600
      "80 2&41250\n";    // S1C starts a new arc: 41.250
  const auto set = parseRinexObservations(crx, "test.crx");
  EXPECT_EQ(set.format, "RINEX 3.04");
  ASSERT_EQ(set.epochs.size(), 4u);
  EXPECT_EQ(formatGpst(set.epochs[0].time), "2021-12-21T00:00:00 GPST");
  EXPECT_EQ(formatGpst(set.epochs[1].time), "2021-12-21T00:00:30 GPST");
  EXPECT_EQ(formatGpst(set.epochs[2].time), "2021-12-21T00:01:00 GPST");
  EXPECT_EQ(formatGpst(set.epochs[3].time), "2021-12-21T00:01:30 GPST");
  const double g01[] = {38.3, 41.65, 39.3, 39.6};
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_NEAR(*sat(set.epochs[k], "G01").cn0("1C"), g01[k], kExact) << k;
  }
  EXPECT_NEAR(*sat(set.epochs[0], "E05").cn0("1C"), 40.6, kExact);
  EXPECT_NEAR(*sat(set.epochs[1], "E05").cn0("1C"), 40.3, kExact);
  EXPECT_EQ(set.epochs[2].find(*SatId::parse("E05")), nullptr);
  EXPECT_NEAR(*sat(set.epochs[3], "E05").cn0("1C"), 41.25, kExact);
  // A difference with no arc open is an error naming the line.
  std::string broken = crx;
  broken.replace(broken.find("80 2&41250"), 10, "80 125");
  try {
    parseRinexObservations(broken, "broken.crx");
    FAIL() << "a difference without an arc must be refused";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 22u);
  }
}

TEST(RinexObs, HatanakaCrinex1) {
  const std::string crx = "1.0                 COMPACT RINEX FORMAT                    CRINEX VERS   / TYPE\n"
                          "RNX2CRX ver.4.0.7                       28-Dec-21 01:01     CRINEX PROG / DATE\n"
                          "     2.11           OBSERVATION DATA    M (MIXED)           RINEX VERSION / TYPE\n"
                          "     3    C1    L1    S1                                    # / TYPES OF OBSERV\n"
                          "                                                            END OF HEADER\n"
                          "&16  2 13  0  0 30.0000000  0  2G02R20\n"
                          "\n"
                          "3&22826564113 3&119954427535 3&44000\n" // S1 44.000
                          "3&23739571129 3&126946181991 3&37250\n" // S1 37.250
                          "              1 &\n"                    // 00:01:00
                          "\n"
                          "1000 2000 -750\n" // 44000 - 750 = 43250
                          "\n";              // R20: nothing
  const auto set = parseRinexObservations(crx, "test.16d");
  EXPECT_EQ(set.format, "RINEX 2.11");
  ASSERT_EQ(set.epochs.size(), 2u);
  EXPECT_EQ(formatGpst(set.epochs[0].time), "2016-02-13T00:00:30 GPST");
  EXPECT_EQ(formatGpst(set.epochs[1].time), "2016-02-13T00:01:00 GPST");
  EXPECT_NEAR(*sat(set.epochs[0], "G02").cn0("1"), 44.0, kExact);
  EXPECT_NEAR(*sat(set.epochs[0], "R20").cn0("1"), 37.25, kExact);
  EXPECT_NEAR(*sat(set.epochs[1], "G02").cn0("1"), 43.25, kExact);
  EXPECT_EQ(set.epochs[1].find(*SatId::parse("R20")), nullptr);
}

// Epochs that come twice or out of order: concatenated logs and receiver restarts. The truth for
// the shared logs is the log read alone (its CSV, every epoch, satellite and signal); for the
// synthetic logs, the records written here.
namespace {

std::string readAll(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// One epoch of a receiver at 45.876 S 170.5 E: GGA, RMC (date 2019-04-12), one GSV of G05 and G10.
std::string epoch(const std::string& hhmmss, int cn0G05, int elevationG10 = 24) {
  return withChecksum("GPGGA," + hhmmss + ".00,4552.65403,S,17030.00668,E,1,12,0.64,14.2,M,1.8,M,,") +
         withChecksum("GPRMC," + hhmmss + ".00,A,4552.65403,S,17030.00668,E,0.0,,120419,,,A") +
         withChecksum("GPGSV,1,1,02,05,40,100," + std::to_string(cn0G05) + ",10," + std::to_string(elevationG10) +
                      ",284,34");
}

// What a receiver sends after a restart before it knows the time: GGA and RMC without one, and
// satellites in view at elevation 0, azimuth 0.
std::string restart() {
  return withChecksum("GPGGA,,,,,,0,,,,M,,M,,") + withChecksum("GPRMC,,V,,,,,,,,,,N") +
         withChecksum("GPGSV,1,1,02,05,00,000,22,17,00,000,30");
}

} // namespace

TEST(Nmea, RepeatedEpochsOfConcatenatedSharedLogsAreKeptOnce) {
  GNSSRAY_REQUIRE_SHARED("nmea/ublox-zed-f9p-nmea.log");
  const auto dir = test::sharedData() / "nmea";
  for (const char* name : {"ublox-zed-f9p-nmea.log", "telit-he910.log", "ublox-8.log", "skytraq-dgps.log"}) {
    SCOPED_TRACE(name);
    const auto alone = readNmea(dir / name);
    const std::string text = readAll(dir / name);
    const auto twice = parseNmea(text + text, "twice.log");
    EXPECT_EQ(formatObservationsCsv(twice), formatObservationsCsv(alone));
    EXPECT_EQ(twice.counts.duplicateEpochs, alone.epochs.size());
    // Once more than in each copy: the second copy's first epoch.
    EXPECT_EQ(twice.counts.outOfOrderEpochs, 2 * alone.counts.outOfOrderEpochs + 1);
    EXPECT_EQ(alone.counts.duplicateEpochs, 0u);
    // The Telit goes back 0.302 s at its first fix: "$GPGGA,105153.71,..." (line 260), then
    // "$GPGGA,105153.408,..." (line 267).
    EXPECT_EQ(alone.counts.outOfOrderEpochs, std::string(name) == "telit-he910.log" ? 1u : 0u);
    // Given as two files: the same, and the source names both.
    const auto files = readNmea(std::vector<std::filesystem::path>{dir / name, dir / name});
    EXPECT_EQ(formatObservationsCsv(files), formatObservationsCsv(alone));
    EXPECT_EQ(files.source, (dir / name).string() + ", " + (dir / name).string());
  }
  // Two receivers' logs of different days, the later one first: sorted, nothing dropped.
  const auto f9p = readNmea(dir / "ublox-zed-f9p-nmea.log"); // 2019
  const auto m8 = readNmea(dir / "ublox-8.log");             // 2017
  const auto both = readNmea(std::vector<std::filesystem::path>{dir / "ublox-zed-f9p-nmea.log", dir / "ublox-8.log"});
  ASSERT_EQ(both.epochs.size(), f9p.epochs.size() + m8.epochs.size());
  const std::string header = "time_utc,sat,signal,cn0_dbhz,el_deg,az_deg\n";
  EXPECT_EQ(formatObservationsCsv(both), formatObservationsCsv(m8) + formatObservationsCsv(f9p).substr(header.size()));
  EXPECT_EQ(both.counts.outOfOrderEpochs, 1u);
  EXPECT_EQ(both.counts.duplicateEpochs, 0u);
}

TEST(Nmea, RestartWithRepeatedAndEarlierEpochs) {
  // 00:40:01-00:40:03, a restart, then 00:40:02 again (the same records), 00:40:00 and 00:40:04.
  const std::string log = epoch("004001", 41) + epoch("004002", 42) + epoch("004003", 43) + restart() +
                          epoch("004002", 42) + epoch("004000", 40) + epoch("004004", 44);
  const auto set = parseNmea(log, "restart.nmea");
  ASSERT_EQ(set.epochs.size(), 5u);
  for (std::size_t k = 0; k < 5; ++k) {
    EXPECT_EQ(formatIso8601Utc(set.epochs[k].time), "2019-04-12T00:40:0" + std::to_string(k) + "Z");
    // The restart's sentences without a time belong to no epoch: 00:40:03 keeps its own G05 and
    // G10, and no G17.
    ASSERT_EQ(set.epochs[k].satellites.size(), 2u) << k;
    EXPECT_EQ(*sat(set.epochs[k], "G05").cn0("1C"), 40.0 + static_cast<double>(k)) << k;
    EXPECT_EQ(*sat(set.epochs[k], "G05").elevationDeg, 40.0) << k;
  }
  EXPECT_EQ(set.counts.duplicateEpochs, 1u);
  EXPECT_EQ(set.counts.outOfOrderEpochs, 2u); // 00:40:02 after 00:40:03, 00:40:00 after 00:40:02
}

TEST(Nmea, RepeatedEpochWithOtherRecordsNamesBothPlaces) {
  // Lines: epoch 1 is lines 1-3, epoch 2 lines 4-6, epoch 2 again lines 7-9 with G05 at 39 dB-Hz.
  const std::string log = epoch("004001", 41) + epoch("004002", 42) + epoch("004002", 39);
  try {
    parseNmea(log, "conflict.nmea");
    ADD_FAILURE() << "a repeated epoch with other records was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "conflict.nmea");
    EXPECT_EQ(e.line(), 7u);
    const std::string what = e.what();
    EXPECT_NE(what.find("2019-04-12T00:40:02Z appears twice"), std::string::npos) << what;
    EXPECT_NE(what.find("satellite G05: C/N0 (dB-Hz) 1C 42.0 vs 1C 39.0"), std::string::npos) << what;
    EXPECT_NE(what.find("conflict.nmea lines 4-6 and conflict.nmea lines 7-9"), std::string::npos) << what;
  }
  // Another elevation, a satellite more, a fix less: each told.
  const auto difference = [](const std::string& second) {
    try {
      parseNmea(epoch("004002", 42) + second, "d.nmea");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(
      difference(epoch("004002", 42, 25)).find("satellite G10: elevation, azimuth 24.00, 284.00 vs 25.00, 284.00"),
      std::string::npos);
  EXPECT_NE(difference(epoch("004002", 42) + withChecksum("GPGSV,1,1,01,17,10,010,30")).find("G17 in the second only"),
            std::string::npos);
  // A receiver sending GGA under two talkers (GP and GN) in one epoch: still one epoch.
  const auto twoTalkers = parseNmea(
      epoch("004001", 41) + withChecksum("GNGGA,004001.00,4552.65403,S,17030.00668,E,1,12,0.64,14.2,M,1.8,M,,"),
      "talkers.nmea");
  EXPECT_EQ(twoTalkers.epochs.size(), 1u);
  EXPECT_EQ(twoTalkers.counts.duplicateEpochs, 0u);
  EXPECT_EQ(twoTalkers.epochs[0].satellites.size(), 2u);
  // Two files: the error names each file with its own line numbers.
  test::TempDir dir;
  writeFileAtomic(dir.path() / "a.nmea", epoch("004001", 41) + epoch("004002", 42));
  writeFileAtomic(dir.path() / "b.nmea", epoch("004002", 38) + epoch("004003", 43));
  try {
    readNmea(std::vector<std::filesystem::path>{dir.path() / "a.nmea", dir.path() / "b.nmea"});
    ADD_FAILURE() << "overlapping files with other records were accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), (dir.path() / "b.nmea").string());
    EXPECT_EQ(e.line(), 1u);
    const std::string what = e.what();
    EXPECT_NE(what.find((dir.path() / "a.nmea").string() + " lines 4-6 and " + (dir.path() / "b.nmea").string() +
                        " lines 1-3"),
              std::string::npos)
        << what;
  }
  EXPECT_THROW(readNmea(std::vector<std::filesystem::path>{}), InputError);
}

// RINEX files spliced or concatenated into one: the same rule as for NMEA. The truth for the
// shared files is the file read alone (its CSV: every epoch, satellite and signal); for the
// synthetic files, the records written here.
namespace {

// A shared observation file's text (.Z inflated) and where its epochs start (after END OF HEADER).
std::pair<std::string, std::size_t> rinexText(const std::filesystem::path& p) {
  std::string text = readAll(p);
  if (p.extension() == ".Z") {
    text = uncompressLzw(text, p.string());
  }
  const auto end = text.find("END OF HEADER");
  return {text, text.find('\n', end) + 1};
}

const std::string kRinex3Header = "     3.04           OBSERVATION DATA    M                   RINEX VERSION / TYPE\n"
                                  "TEST                                                        MARKER NAME\n"
                                  "G    2 C1C S1C                                              SYS / # / OBS TYPES\n"
                                  "                                                            END OF HEADER\n";

// One RINEX 3 epoch at 2023-09-06 00:00:ss GPST, flag `flag`: G05 at `cn0G05` dB-Hz, G10 at 35.
std::string rinexEpoch(int ss, double cn0G05, int flag = 0) {
  char line[64];
  std::snprintf(line, sizeof line, "> 2023 09 06 00 00 %2d.0000000  %d  2\n", ss, flag);
  char g05[64];
  std::snprintf(g05, sizeof g05, "G05  20000000.000 7%14.3f 7\n", cn0G05);
  return std::string(line) + g05 + "G10  21000000.000 7        35.000 7\n";
}

} // namespace

TEST(RinexObs, RepeatedEpochsOfSplicedSharedFilesAreKeptOnce) {
  GNSSRAY_REQUIRE_SHARED("obs/TWTF00TWN_R_20232490000_01D_30S_MO.rnx");
  for (const char* name :
       {"TWTF00TWN_R_20232490000_01D_30S_MO.rnx", "pixel6.23o", "orekit_2016-02-13/badg0440.16o.Z"}) {
    SCOPED_TRACE(name);
    const auto [text, body] = rinexText(test::sharedData() / "obs" / name);
    const auto alone = parseRinexObservations(text, "alone");
    const std::string csv = formatObservationsCsv(alone);
    const std::size_t n = alone.epochs.size();
    ASSERT_GT(n, 2u);
    EXPECT_EQ(alone.counts.duplicateEpochs, 0u);
    EXPECT_EQ(alone.counts.outOfOrderEpochs, 0u);
    // The epochs twice after one header (two overlapping files spliced): each kept once; the
    // second copy's first epoch goes back in time.
    const auto spliced = parseRinexObservations(text + text.substr(body), "spliced");
    EXPECT_EQ(formatObservationsCsv(spliced), csv);
    EXPECT_EQ(spliced.counts.duplicateEpochs, n);
    EXPECT_EQ(spliced.counts.outOfOrderEpochs, 1u);
    // The whole file twice (cat a a): the second header is read as the start of a second file.
    const auto twice = parseRinexObservations(text + text, "twice");
    EXPECT_EQ(formatObservationsCsv(twice), csv);
    EXPECT_EQ(twice.counts.duplicateEpochs, n);
    EXPECT_EQ(twice.counts.outOfOrderEpochs, 1u);
    EXPECT_EQ(twice.marker, alone.marker);
    // The last epoch written again right after itself (no step back in time: kept twice before).
    if (text[body] == '>') { // RINEX 3: the last epoch record starts at the last '>'
      const auto last = text.rfind("\n>") + 1;
      const auto repeated = parseRinexObservations(text + text.substr(last), "repeated");
      EXPECT_EQ(formatObservationsCsv(repeated), csv);
      EXPECT_EQ(repeated.counts.duplicateEpochs, 1u);
      EXPECT_EQ(repeated.counts.outOfOrderEpochs, 0u);
    }
  }
  // Two stations concatenated: refused at the second header, which names both markers.
  const auto [twtf, twtfBody] = rinexText(test::sharedData() / "obs/TWTF00TWN_R_20232490000_01D_30S_MO.rnx");
  const auto [badg, badgBody] = rinexText(test::sharedData() / "obs/orekit_2016-02-13/badg0440.16o.Z");
  try {
    parseRinexObservations(twtf + badg, "two.rnx");
    ADD_FAILURE() << "two stations' files concatenated were accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "two.rnx");
    EXPECT_EQ(e.line(), static_cast<std::uint64_t>(std::count(twtf.begin(), twtf.end(), '\n') + 1));
    const std::string what = e.what();
    EXPECT_NE(what.find("marker 'BADG', expected the marker of the first header, 'TWTF'"), std::string::npos) << what;
  }
}

TEST(RinexObs, EpochsOutOfOrderAreSortedAndConflictingRepeatsNamed) {
  // 00:00:10, 00:00:20, then 00:00:00 and 00:00:20 again with the same records, then 00:00:30.
  const auto set = parseRinexObservations(kRinex3Header + rinexEpoch(10, 41) + rinexEpoch(20, 42) + rinexEpoch(0, 40) +
                                              rinexEpoch(20, 42) + rinexEpoch(30, 43),
                                          "order.rnx");
  ASSERT_EQ(set.epochs.size(), 4u);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_EQ(formatGpst(set.epochs[k].time), "2023-09-06T00:00:" + std::to_string(k) + "0 GPST");
    EXPECT_EQ(*sat(set.epochs[k], "G05").cn0("1C"), 40.0 + static_cast<double>(k)) << k;
  }
  EXPECT_EQ(set.counts.outOfOrderEpochs, 1u); // 00:00:00 after 00:00:20
  EXPECT_EQ(set.counts.duplicateEpochs, 1u);
  // Lines: header 1-4, epochs 5-7, 8-10, then 00:00:10 again at 11-13 with G05 at 39 dB-Hz.
  try {
    parseRinexObservations(kRinex3Header + rinexEpoch(10, 41) + rinexEpoch(20, 42) + rinexEpoch(10, 39), "c.rnx");
    ADD_FAILURE() << "a repeated epoch with other records was accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "c.rnx");
    EXPECT_EQ(e.line(), 11u);
    const std::string what = e.what();
    // 00:00:10 GPST is 18 leap seconds ahead of UTC.
    EXPECT_NE(what.find("RINEX epoch 2023-09-05T23:59:52Z"), std::string::npos) << what;
    EXPECT_NE(what.find("appears twice with different records (satellite G05: C/N0 (dB-Hz) 1C 41.0 vs 1C 39.0)"),
              std::string::npos)
        << what;
    EXPECT_NE(what.find("c.rnx lines 5-7 and c.rnx lines 11-13"), std::string::npos) << what;
  }
  // The same signals but another epoch flag (1: power failure before the epoch) is a conflict too.
  try {
    parseRinexObservations(kRinex3Header + rinexEpoch(10, 41) + rinexEpoch(10, 41, 1), "f.rnx");
    ADD_FAILURE() << "a repeated epoch with another flag was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("(epoch flag 0 vs 1)"), std::string::npos) << e.what();
  }
  // Two synthetic files concatenated, the second with its own header and an earlier epoch first.
  const auto two = parseRinexObservations(kRinex3Header + rinexEpoch(10, 41) + rinexEpoch(20, 42) + kRinex3Header +
                                              rinexEpoch(0, 40) + rinexEpoch(20, 42),
                                          "two.rnx");
  ASSERT_EQ(two.epochs.size(), 3u);
  EXPECT_EQ(two.counts.outOfOrderEpochs, 1u);
  EXPECT_EQ(two.counts.duplicateEpochs, 1u);
}
