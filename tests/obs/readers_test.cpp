// The readers added for phones among buildings: RINEX 4.01, the phone's NMEA numbering and what
// it skips, Android GnssLogger logs, the list of formats and the band selector. Truths: the shared
// files themselves (counted here independently with plain string scans) and fixtures written by
// hand from the formats' descriptions (Google's GnssLogger, Android's GnssMeasurement fields).
#include "gnssray/core/error.hpp"
#include "gnssray/core/io.hpp"
#include "gnssray/core/text.hpp"
#include "gnssray/obs/observations.hpp"

#include "support/temp_dir.hpp"
#include "test_config.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>

using namespace gnssray;

namespace {

const char* kWalk1 = "urban/ramat-gan/bursa_rectangle7_route1/gnss_log_2025_10_05_11_31_48";

/// Every satellite group of every GSV sentence of an NMEA text, counted by plain splitting.
std::size_t gsvGroups(const std::string& text) {
  std::size_t n = 0;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const auto d = line.find('$');
    const auto star = line.find('*', d);
    if (d == std::string::npos || star == std::string::npos || line.substr(d + 3, 3) != "GSV") continue;
    const auto f = split(std::string_view(line).substr(d + 1, star - d - 1), ',');
    const std::size_t groups = (f.size() - 4) / 4;
    for (std::size_t g = 0; g < groups; ++g)
      n += trim(f[4 + 4 * g]).empty() ? 0 : 1;
  }
  return n;
}

} // namespace

TEST(Rinex4, PhoneFilesReadWithEverySignalStrength) {
  GNSSRAY_REQUIRE_SHARED(std::string(kWalk1) + ".25o");
  const auto path = test::sharedData() / (std::string(kWalk1) + ".25o");
  const ObservationSet set = readObservations(path);
  EXPECT_EQ(set.format, "RINEX 4.01");
  EXPECT_FALSE(set.positionEcef.has_value()); // the phone writes 0,0,0 / no APPROX POSITION
  // Independent count: the '>' epoch lines of the file.
  const std::string text = readTextFile(path);
  std::size_t epochs = 0;
  for (std::size_t p = text.find("\n>"); p != std::string::npos; p = text.find("\n>", p + 1))
    ++epochs;
  EXPECT_EQ(set.epochs.size(), epochs);
  // The first record of the first epoch: G04 S1C 44.100, S5Q 40.400 (columns 4-18 of each field).
  const auto* g04 = set.epochs.front().find(SatId{'G', 4});
  ASSERT_NE(g04, nullptr);
  ASSERT_EQ(g04->signals.size(), 2u);
  EXPECT_EQ(g04->signals[0].code, "1C");
  EXPECT_DOUBLE_EQ(g04->signals[0].cn0DbHz, 44.1);
  EXPECT_EQ(g04->signals[1].code, "5Q");
  EXPECT_DOUBLE_EQ(g04->signals[1].cn0DbHz, 40.4);
}

TEST(Rinex4, VersionFiveIsRefusedNamingTheVersions) {
  const std::string text = "     5.00           OBSERVATION DATA    M                   RINEX VERSION / TYPE\n";
  try {
    parseRinexObservations(text, "v5.rnx");
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("4.00-4.02"), std::string::npos) << e.what();
    EXPECT_EQ(e.line(), 1u);
  }
}

TEST(NmeaPhone, EveryGsvSatelliteIsReadOrCountedSkipped) {
  GNSSRAY_REQUIRE_SHARED(std::string(kWalk1) + ".nmea");
  const auto path = test::sharedData() / (std::string(kWalk1) + ".nmea");
  const ObservationSet set = readNmea(path);
  const std::size_t groups = gsvGroups(readTextFile(path));
  EXPECT_EQ(set.counts.satelliteReports, groups);
  std::uint64_t skipped = 0;
  for (const auto& [why, n] : set.counts.skippedReports)
    skipped += n;
  // This phone's numbering is all known: nothing is skipped, and its Galileo (101-136) is read.
  EXPECT_EQ(skipped, 0u);
  std::set<char> systems;
  for (const auto& e : set.epochs)
    for (const auto& s : e.satellites)
      systems.insert(s.sat.system);
  EXPECT_TRUE(systems.count('E')) << "Galileo PRN+100 dropped";
  EXPECT_TRUE(systems.count('C'));
  EXPECT_EQ(nmeaSatellite("GA", 107), (SatId{'E', 7}));
  EXPECT_EQ(nmeaSatellite("BD", 206), (SatId{'C', 6}));
}

TEST(NmeaPhone, UnknownNumbersAndSignalIdsAreCountedByReason) {
  // GA 150 is in no numbering; GP signal id 9 has no RINEX code; the u-blox empty id gives no C/N0.
  const std::string log = "$GPRMC,000000.00,A,0000.000,N,00000.000,E,0,0,010120,,,A*69\n"
                          "$GAGSV,1,1,01,150,10,100,30,7*5D\n"
                          "$GPGSV,1,1,01,05,20,100,40,9*5D\n";
  // (checksums computed for the bodies above)
  const auto fix = [](std::string s) {
    std::string out;
    for (const auto line : split(s, '\n')) {
      if (line.empty()) continue;
      const auto star = line.find('*');
      unsigned sum = 0;
      for (char c : line.substr(1, star - 1))
        sum ^= static_cast<unsigned char>(c);
      char hex[3];
      std::snprintf(hex, sizeof hex, "%02X", sum);
      out += std::string(line.substr(0, star + 1)) + hex + "\n";
    }
    return out;
  };
  const ObservationSet set = parseNmea(fix(log), "t.nmea");
  EXPECT_EQ(set.counts.satelliteReports, 2u);
  EXPECT_EQ(set.counts.skippedReports.at("GSV satellite number outside the numberings of talker GA"), 1u);
  EXPECT_EQ(set.counts.skippedReports.at("GSV signal id 9 unknown for system G (elevation and azimuth kept)"), 1u);
}

TEST(GnssLogger, RawStatusAndFixRecordsMakeEpochs) {
  // Written from the GnssLogger README's header lines; times: TimeNanos - FullBiasNanos - BiasNanos
  // is the GPS time in ns: 1400035218.4 s after the GPS epoch, which is Unix time 1716000000.4 s
  // (315964800 s between the epochs, 18 leap seconds) as in the utcTimeMillis column.
  const std::string log =
      "# Header Description:\n"
      "# "
      "Raw,utcTimeMillis,TimeNanos,FullBiasNanos,BiasNanos,Svid,Cn0DbHz,CarrierFrequencyHz,ConstellationType,CodeType\n"
      "# Status,UnixTimeMillis,SignalCount,SignalIndex,ConstellationType,Svid,CarrierFrequencyHz,Cn0DbHz,"
      "AzimuthDegrees,ElevationDegrees,UsedInFix\n"
      "# Fix,Provider,LatitudeDegrees,LongitudeDegrees,AltitudeMeters,SpeedMps,AccuracyMeters,BearingDegrees,"
      "UnixTimeMillis\n"
      "Status,1716000000000,3,0,1,5,1575420000,41.0,120.0,35.0,1\n"
      "Status,1716000000000,3,1,6,11,1575420000,38.0,200.0,60.0,0\n"
      "Status,1716000000000,3,2,3,95,1602000000,30.0,10.0,20.0,0\n"
      "Raw,1716000000400,5000000000,-1400035213400000000,0.0,5,42.5,1575420030,1,C\n"
      "Raw,1716000000400,5000000000,-1400035213400000000,0.0,5,39.0,1176450000,1,Q\n"
      "Raw,1716000000400,5000000000,-1400035213400000000,0.0,11,37.25,1575420000,6,C\n"
      "Raw,1716000000400,5000000000,-1400035213400000000,0.0,23,33.0,1561098000,5,I\n"
      "Fix,GPS,32.08,34.80,50.5,0,3,0,1716000000400\n"
      "NMEA,$GPGGA,...,1716000000400\n";
  const ObservationSet set = parseObservations(log, "gnss_log.txt");
  EXPECT_EQ(set.format, "GnssLogger");
  ASSERT_EQ(set.epochs.size(), 1u);
  const auto& e = set.epochs.front();
  EXPECT_EQ(e.time.nanoseconds(), 1400035218400000000);
  EXPECT_EQ(e.time.nanoseconds(),
            GpsTime::fromNanoseconds(0).nanoseconds() + (1716000000400 - 315964800000 + 18000) * 1000000);
  const auto* g5 = e.find(SatId{'G', 5});
  ASSERT_NE(g5, nullptr);
  ASSERT_EQ(g5->signals.size(), 2u);
  EXPECT_EQ(g5->signals[0].code, "1C");
  EXPECT_DOUBLE_EQ(g5->signals[0].cn0DbHz, 42.5);
  EXPECT_EQ(g5->signals[1].code, "5Q");
  EXPECT_DOUBLE_EQ(*g5->elevationDeg, 35.0); // from the Status record 0.4 s before
  EXPECT_TRUE(g5->usedInFix);
  const auto* e11 = e.find(SatId{'E', 11});
  ASSERT_NE(e11, nullptr);
  EXPECT_DOUBLE_EQ(*e11->azimuthDeg, 200.0);
  const auto* c23 = e.find(SatId{'C', 23});
  ASSERT_NE(c23, nullptr);
  EXPECT_EQ(c23->signals[0].code, "2I"); // B1I is band 2 in RINEX 3
  ASSERT_TRUE(e.fix.has_value());
  EXPECT_DOUBLE_EQ(e.fix->heightM, 50.5);
  // The GLONASS satellite known only by its channel (Svid 95) is counted, not guessed.
  EXPECT_EQ(set.counts.skippedReports.at("GnssLogger GLONASS record known only by its frequency channel (Svid 93-106)"),
            1u);
}

TEST(GnssLogger, AFieldThatIsNoNumberIsAnErrorWithItsLine) {
  const std::string log = "# Raw,utcTimeMillis,TimeNanos,FullBiasNanos,BiasNanos,Svid,Cn0DbHz,ConstellationType\n"
                          "Raw,1716000000400,5000000000,-1400035213400000000,0.0,x5,42.5,1\n";
  try {
    parseGnssLogger(log, "bad.txt");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), 2u);
    EXPECT_NE(std::string(e.what()).find("Svid"), std::string::npos) << e.what();
  }
}

TEST(ObservationFormats, OneListRecognisesEachFormatByContent) {
  std::set<std::string> names;
  for (const auto& f : observationFormats())
    names.insert(f.name);
  EXPECT_EQ(names, (std::set<std::string>{"RINEX", "Hatanaka RINEX", "NMEA", "GnssLogger"}));
  EXPECT_EQ(
      observationFormatOf("     3.04           OBSERVATION DATA    M                   RINEX VERSION / TYPE\n", "x.dat")
          .name,
      "RINEX");
  EXPECT_EQ(observationFormatOf("NMEA,$GPGGA,1,2,3*00,1\n", "x.dat").name, "NMEA");
  EXPECT_EQ(observationFormatOf("# Raw,utcTimeMillis\n", "x.dat").name, "GnssLogger");
  EXPECT_EQ(observationFormatOf("nothing here\n", "walk.nmea").name, "NMEA"); // by extension
  EXPECT_THROW(observationFormatOf("nothing here\n", "walk.bin"), InputError);
}

TEST(SignalSelector, BandsAcrossSystems) {
  EXPECT_TRUE(signalMatches('G', "1C", "L1"));
  EXPECT_TRUE(signalMatches('R', "1C", "L1"));
  EXPECT_TRUE(signalMatches('E', "1X", "l1"));
  EXPECT_TRUE(signalMatches('C', "2I", "L1")); // B1I
  EXPECT_TRUE(signalMatches('C', "1P", "L1")); // B1C
  EXPECT_FALSE(signalMatches('C', "5X", "L1"));
  EXPECT_TRUE(signalMatches('C', "5X", "L5")); // B2a
  EXPECT_TRUE(signalMatches('E', "5Q", "E5a"));
  EXPECT_FALSE(signalMatches('G', "5Q", "L1"));
  EXPECT_TRUE(signalMatches('G', "1C", "1"));
  EXPECT_TRUE(signalMatches('G', "1C", "1C"));
  EXPECT_FALSE(signalMatches('G', "1W", "1C"));
  EXPECT_NO_THROW(validateSignalSelector("B2a"));
  EXPECT_THROW(validateSignalSelector("L9x"), ConfigurationError);
  SatelliteObservation c;
  c.sat = {'C', 19};
  c.signals = {{"2I", 31.0}, {"1P", 36.5}, {"5X", 40.0}};
  EXPECT_DOUBLE_EQ(*c.cn0("L1"), 36.5); // the strongest of the band across its signals
  EXPECT_DOUBLE_EQ(*c.cn0("2"), 31.0);
}
