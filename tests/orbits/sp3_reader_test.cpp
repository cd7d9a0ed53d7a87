// SP3 reader: real files (values checked against the text of the files), every edge-case file,
// and hand-made corruptions. Bad input must give an InputError naming file and line, or a
// documented recovery with a warning; never a crash.
#include "gnssray/orbits/sp3.hpp"

#include "gnssray/core/error.hpp"
#include "orbits_test_util.hpp"
#include "test_config.hpp"

#include <gtest/gtest.h>
#include <zlib.h>

#include <cmath>

using namespace gnssray;
using gnssray::test::joinLines;
using gnssray::test::lines;
using gnssray::test::sharedData;
using gnssray::test::slurp;
using gnssray::test::TempDir;

namespace {

const std::string kOrbits = "orbits/";
const std::string kEdge = "orbits/edge_cases/";

// Runs `fn`, expecting an InputError whose line is `line` and whose message contains `part`.
template <typename Fn>
void expectInputError(Fn fn, std::uint64_t line, const std::string& part) {
  try {
    fn();
    ADD_FAILURE() << "expected an InputError containing '" << part << "'";
  } catch (const InputError& e) {
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find('\0'), std::string::npos);
  }
}

const Sp3Record* find(const Sp3Epoch& e, const std::string& id) {
  for (const auto& r : e.records) {
    if (r.sat.str() == id) {
      return &r;
    }
  }
  return nullptr;
}

bool hasWarning(const Sp3File& f, const std::string& part) {
  for (const auto& w : f.warnings) {
    if (w.find(part) != std::string::npos) {
      return true;
    }
  }
  return false;
}

// A small valid SP3-c text: 3 GPS satellites, 4 epochs 900 s apart.
std::string smallFile() {
  std::string s = test::sp3Header({"G01", "G02", "G03"}, 4, "2019  4 12  0  0  0.00000000", 900.0);
  for (int e = 0; e < 4; ++e) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "*  2019  4 12  0 %2d  0.00000000", e * 15);
    s += std::string(buf) + "\n";
    for (int k = 1; k <= 3; ++k) {
      s += test::pLine("G0" + std::to_string(k), 10000.0 * k + e, 20000.0 - e, 5000.0 + k, 12.5) + "\n";
    }
  }
  return s + "EOF\n";
}

} // namespace

TEST(Sp3Reader, WuhanMgexHeaderAndRecords) {
  GNSSRAY_REQUIRE_SHARED(kOrbits + "WUM0MGXFIN_20191020000_01D_15M_ORB.SP3");
  const auto f = readSp3(sharedData() / kOrbits / "WUM0MGXFIN_20191020000_01D_15M_ORB.SP3");
  EXPECT_EQ(f.header.version, 'c');
  EXPECT_EQ(f.header.dataType, 'P');
  EXPECT_EQ(f.header.coordinateFrame, "IGb08");
  EXPECT_EQ(f.header.agency, "WHU");
  EXPECT_EQ(f.header.orbitType, "FIT");
  EXPECT_EQ(f.header.timeScale, TimeScale::GPST);
  EXPECT_EQ(f.header.declaredEpochs, 96);
  EXPECT_DOUBLE_EQ(f.header.intervalS, 900.0);
  EXPECT_DOUBLE_EQ(f.intervalS, 900.0);
  ASSERT_EQ(f.header.satellites.size(), 108u);
  EXPECT_EQ(f.header.satellites.front().str(), "G01");
  EXPECT_EQ(f.header.satellites.back().str(), "J07");
  ASSERT_EQ(f.epochs.size(), 96u);
  // Line 1 and line 2 agree: 2019-04-12 00:00 GPST is GPS week 2048, 432000 s.
  EXPECT_EQ(f.header.firstEpoch, GpsTime::fromWeekSeconds(2048, 432000.0));
  EXPECT_EQ(f.epochs.front().time, f.header.firstEpoch);
  EXPECT_EQ(f.epochs.back().time - f.epochs.front().time, 95 * 900.0);
  // "PG01  19530.176674   9444.619027  15364.535089   -199.837937" (line 34).
  const auto* g01 = find(f.epochs.front(), "G01");
  ASSERT_NE(g01, nullptr);
  ASSERT_TRUE(g01->hasPosition);
  EXPECT_NEAR(g01->positionM.x(), 19530176.674, 1e-6);
  EXPECT_NEAR(g01->positionM.y(), 9444619.027, 1e-6);
  EXPECT_NEAR(g01->positionM.z(), 15364535.089, 1e-6);
  EXPECT_NEAR(g01->clockS, -199.837937e-6, 1e-15);
  // "PE11  12860.790207  21285.126197 -16072.094306   5708.065459" (line 94).
  const auto* e11 = find(f.epochs.front(), "E11");
  ASSERT_NE(e11, nullptr);
  EXPECT_NEAR(e11->positionM.z(), -16072094.306, 1e-6);
  EXPECT_TRUE(f.warnings.empty());
  const auto counts = f.satelliteCounts();
  EXPECT_EQ(counts.size(), 108u);
  EXPECT_EQ(f.skippedTotal(), 0u);
}

TEST(Sp3Reader, GzipIsReadDirectlyAndEqualsPlain) {
  GNSSRAY_REQUIRE_SHARED(kOrbits + "WUM0MGXFIN_20191010000_01D_15M_ORB.SP3");
  const auto plainPath = sharedData() / kOrbits / "WUM0MGXFIN_20191010000_01D_15M_ORB.SP3";
  const std::string raw = slurp(plainPath);
  TempDir dir;
  const auto gzPath = dir.path() / "copy.sp3.gz";
  gzFile gz = gzopen(gzPath.string().c_str(), "wb");
  ASSERT_NE(gz, nullptr);
  ASSERT_EQ(gzwrite(gz, raw.data(), static_cast<unsigned>(raw.size())), static_cast<int>(raw.size()));
  gzclose(gz);
  const auto a = readSp3(plainPath);
  const auto b = readSp3(gzPath);
  ASSERT_EQ(a.epochs.size(), b.epochs.size());
  for (std::size_t i = 0; i < a.epochs.size(); ++i) {
    ASSERT_EQ(a.epochs[i].records.size(), b.epochs[i].records.size());
    for (std::size_t k = 0; k < a.epochs[i].records.size(); ++k) {
      EXPECT_EQ(a.epochs[i].records[k].positionM, b.epochs[i].records[k].positionM);
    }
  }
}

TEST(Sp3Reader, CodeSp3dGzipMultiGnss) {
  GNSSRAY_REQUIRE_SHARED(kOrbits + "COD0MGXFIN_20230500000_01D_05M_ORB.SP3.gz");
  const auto f = readSp3(sharedData() / kOrbits / "COD0MGXFIN_20230500000_01D_05M_ORB.SP3.gz");
  EXPECT_EQ(f.header.version, 'd');
  EXPECT_EQ(f.header.coordinateFrame, "IGS20");
  EXPECT_EQ(f.header.agency, "AIUB");
  ASSERT_EQ(f.header.satellites.size(), 118u);
  EXPECT_EQ(f.epochs.size(), 289u); // 00:00 to 24:00 inclusive
  EXPECT_DOUBLE_EQ(f.intervalS, 300.0);
  std::map<char, int> perSystem;
  for (const auto& [sat, n] : f.satelliteCounts()) {
    ++perSystem[sat.system];
  }
  // The data README: C37 E26 G32 J3 R20.
  EXPECT_EQ(perSystem['C'], 37);
  EXPECT_EQ(perSystem['E'], 26);
  EXPECT_EQ(perSystem['G'], 32);
  EXPECT_EQ(perSystem['J'], 3);
  EXPECT_EQ(perSystem['R'], 20);
  // "PG01  20308.731285  11790.619637  12427.122166    211.020877"
  const auto* g01 = find(f.epochs.front(), "G01");
  ASSERT_NE(g01, nullptr);
  EXPECT_NEAR(g01->positionM.x(), 20308731.285, 1e-6);
}

TEST(Sp3Reader, NulBytesInEsaCommentsAreTolerated) {
  GNSSRAY_REQUIRE_SHARED(kOrbits + "esa18836.sp3");
  const auto path = sharedData() / kOrbits / "esa18836.sp3";
  ASSERT_NE(slurp(path).find('\0'), std::string::npos) << "the file is expected to hold NUL bytes";
  const auto f = readSp3(path);
  EXPECT_EQ(f.epochs.size(), 96u);
  EXPECT_EQ(f.satelliteCounts().size(), 55u);
  bool sawMasked = false;
  for (const auto& c : f.header.comments) {
    EXPECT_EQ(c.find('\0'), std::string::npos);
    sawMasked = sawMasked || c.find("PCV:\\x00\\x00") != std::string::npos; // escaped, as in messages
  }
  EXPECT_TRUE(sawMasked);
}

TEST(Sp3Reader, EveryRealFileParses) {
  GNSSRAY_REQUIRE_SHARED(kOrbits);
  int n = 0;
  for (const auto& entry : std::filesystem::directory_iterator(sharedData() / kOrbits)) {
    if (!entry.is_regular_file()) {
      continue;
    }
    SCOPED_TRACE(entry.path().string());
    const auto f = readSp3(entry.path());
    EXPECT_GE(f.epochs.size(), 96u);
    EXPECT_TRUE(f.warnings.empty()) << f.warnings.front();
    for (std::size_t i = 1; i < f.epochs.size(); ++i) {
      EXPECT_EQ(f.epochs[i].time - f.epochs[i - 1].time, f.intervalS);
    }
    ++n;
  }
  EXPECT_EQ(n, 9);
}

TEST(Sp3EdgeCases, VelocityRecordsExampleC) {
  GNSSRAY_REQUIRE_SHARED(kEdge + "example-c-2.sp3");
  for (const char* name : {"example-c-2.sp3", "example-d-2.sp3"}) {
    SCOPED_TRACE(name);
    const auto f = readSp3(sharedData() / kEdge / name);
    EXPECT_EQ(f.header.dataType, 'V');
    ASSERT_EQ(f.epochs.size(), 2u);
    const auto* g01 = find(f.epochs.front(), "G01");
    ASSERT_NE(g01, nullptr);
    // "VG01  20298.880364 -18462.044804   1381.387685" in dm/s.
    ASSERT_TRUE(g01->hasVelocity);
    EXPECT_NEAR(g01->velocityMps.x(), 2029.8880364, 1e-9);
    EXPECT_NEAR(g01->velocityMps.y(), -1846.2044804, 1e-9);
    EXPECT_NEAR(g01->velocityMps.z(), 138.1387685, 1e-9);
    EXPECT_NEAR(g01->positionM.x(), -11044805.8, 1e-6);
    // The second epoch is 2001-08-09 23:45, all zeros for G03: missing, not a position at the geocentre.
    const auto* g03 = find(f.epochs.back(), "G03");
    ASSERT_NE(g03, nullptr);
    EXPECT_FALSE(g03->hasPosition);
    EXPECT_FALSE(g03->hasVelocity);
    EXPECT_GT(f.missingPositions, 0u);
    EXPECT_EQ(f.epochs.back().time - f.epochs.front().time, 86400.0 + 23 * 3600.0 + 45 * 60.0);
    EXPECT_TRUE(hasWarning(f, "disagrees with the epoch spacing"));
  }
}

TEST(Sp3EdgeCases, ManySatellitesWithLeoRecordsSkipped) {
  GNSSRAY_REQUIRE_SHARED(kEdge + "issue1327-136-sats.sp3");
  const auto f = readSp3(sharedData() / kEdge / "issue1327-136-sats.sp3");
  ASSERT_EQ(f.header.satellites.size(), 136u); // 8 '+' lines: more than SP3-c's 5
  EXPECT_EQ(f.header.satellites.back().str(), "L26");
  EXPECT_EQ(f.epochs.size(), 4u);
  ASSERT_EQ(f.skippedRecords.count('L'), 1u);
  EXPECT_EQ(f.skippedRecords.at('L'), 17u * 4u); // 17 LEOs at 4 epochs
  for (const auto& e : f.epochs) {
    for (const auto& r : e.records) {
      EXPECT_NE(r.sat.system, 'L');
    }
  }
  EXPECT_EQ(f.satelliteCounts().size(), 136u - 17u);
}

TEST(Sp3EdgeCases, LeoOnlyUtcFileWithoutEof) {
  GNSSRAY_REQUIRE_SHARED(kEdge + "issue895-no-eof.sp3");
  const auto f = readSp3(sharedData() / kEdge / "issue895-no-eof.sp3");
  EXPECT_EQ(f.header.timeScale, TimeScale::UTC);
  ASSERT_EQ(f.epochs.size(), 1u);
  // 2021-12-26 00:00:00 UTC is 00:00:18 GPST.
  EXPECT_EQ(formatGpst(f.epochs.front().time), "2021-12-26T00:00:18 GPST");
  EXPECT_TRUE(f.epochs.front().records.empty());
  EXPECT_EQ(f.skippedTotal(), 2u); // one P and one V record of L51
  EXPECT_TRUE(hasWarning(f, "no EOF line"));
  EXPECT_EQ(f.header.comments.size(), 4u); // the "%/*" lines
}

TEST(Sp3EdgeCases, MissingEofAndTruncatedLine) {
  GNSSRAY_REQUIRE_SHARED(kEdge + "missing-eof.sp3");
  const auto m = readSp3(sharedData() / kEdge / "missing-eof.sp3");
  EXPECT_EQ(m.epochs.size(), 1u);
  EXPECT_TRUE(hasWarning(m, "missing-eof.sp3:24: no EOF line"));
  EXPECT_TRUE(hasWarning(m, "header declares 192 epochs, the file has 1"));

  // The last line "PG04 -16148.976900   8606.630600  19407.845050    617." ends the file
  // without a newline: it is dropped with a warning, the three complete records are kept.
  const auto t = readSp3(sharedData() / kEdge / "truncated-line.sp3");
  ASSERT_EQ(t.epochs.size(), 1u);
  EXPECT_EQ(t.epochs.front().records.size(), 3u);
  EXPECT_EQ(find(t.epochs.front(), "G04"), nullptr);
  EXPECT_TRUE(hasWarning(t, "truncated-line.sp3:27: file ends inside this line"));
}

TEST(Sp3EdgeCases, RemainingFiles) {
  GNSSRAY_REQUIRE_SHARED(kEdge);
  {
    const auto f = readSp3(sharedData() / kEdge / "missing-standard-deviation.sp3");
    EXPECT_EQ(f.epochs.size(), 21u);
    EXPECT_EQ(f.missingPositions, 0u);
    EXPECT_TRUE(f.warnings.empty());
  }
  {
    const auto f = readSp3(sharedData() / kEdge / "three-hours.sp3");
    EXPECT_EQ(f.epochs.size(), 36u);
    EXPECT_EQ(f.satelliteCounts().size(), 2u); // " 00" padding ids are not satellites
    EXPECT_EQ(f.header.satellites.size(), 2u);
  }
  for (const char* name : {"gbm19500_large_gap.sp3", "gbm19500_truncated.sp3"}) {
    const auto f = readSp3(sharedData() / kEdge / name);
    EXPECT_EQ(f.epochs.size(), 2u);
    EXPECT_EQ(f.header.satellites.size(), 87u);
    EXPECT_DOUBLE_EQ(f.intervalS, 300.0);
  }
  // Every file of the folder either parses or fails with an InputError: nothing else.
  for (const auto& entry : std::filesystem::directory_iterator(sharedData() / kEdge)) {
    SCOPED_TRACE(entry.path().string());
    EXPECT_NO_THROW(readSp3(entry.path()));
  }
}

TEST(Sp3Reader, Sp3aWithoutSystemLetters) {
  // SP3-a: satellite ids are bare numbers (GPS), no time system in the %c line.
  std::string pad;
  for (int i = 0; i < 15; ++i) {
    pad += "  0";
  }
  std::string rest;
  for (int i = 0; i < 17; ++i) {
    rest += "  0";
  }
  std::string s = "#aP2001  8  8  0  0  0.00000000       2 ORBIT IGS97 HLM  IGS\n"
                  "## 1126 259200.00000000   900.00000000 52129 0.0000000000000\n"
                  "+    2     1 12" +
                  pad + "\n";
  for (int i = 0; i < 4; ++i) {
    s += "+        " + rest + "\n";
  }
  s += "++         7  8  0  0  0  0  0  0  0  0  0  0  0  0  0  0  0\n"
       "%c cc cc ccc ccc cccc cccc cccc cccc ccccc ccccc ccccc ccccc\n"
       "/* SP3-a\n"
       "*  2001  8  8  0  0  0.00000000\n";
  s += test::pLine("  1", -11044.8058, -10475.67235, 21929.4182, 189.1633) + "\n";
  s += test::pLine(" 12", 9335.60645, -21952.99075, -11624.35015, 54.7567) + "\n";
  s += "*  2001  8  8  0 15  0.00000000\n";
  s += test::pLine("  1", -11044.0, -10475.0, 21929.0, 999999.999999) + "\n";
  s += test::pLine(" 12", 9335.0, -21952.0, -11624.0, 54.7567) + "\nEOF\n";
  const auto f = parseSp3(s, "a.sp3");
  EXPECT_EQ(f.header.version, 'a');
  ASSERT_EQ(f.header.satellites.size(), 2u);
  EXPECT_EQ(f.header.satellites[0].str(), "G01");
  EXPECT_EQ(f.header.satellites[1].str(), "G12");
  EXPECT_EQ(f.header.timeScale, TimeScale::GPST);
  ASSERT_EQ(f.epochs.size(), 2u);
  EXPECT_EQ(f.epochs[0].records[1].sat.str(), "G12");
  EXPECT_TRUE(std::isnan(f.epochs[1].records[0].clockS)); // 999999.999999 = missing clock
  EXPECT_NEAR(f.epochs[1].records[1].clockS, 54.7567e-6, 1e-15);
  EXPECT_TRUE(f.warnings.empty());
}

TEST(Sp3Reader, TimeSystemsConvertToGpst) {
  // The same reading 2019-04-12 00:00:00 in each SP3 time system, and its GPST instant.
  const GpsTime gpst = GpsTime::fromWeekSeconds(2048, 432000.0);
  struct Case {
    const char* ts;
    double gpstMinusReadingS;
  };
  for (const Case c : {Case{"GPS", 0.0}, Case{"GAL", 0.0}, Case{"QZS", 0.0}, Case{"IRN", 0.0}, Case{"UTC", 18.0},
                       Case{"TAI", -19.0}, Case{"BDT", 14.0}, Case{"GLO", 18.0 - 3 * 3600.0}}) {
    SCOPED_TRACE(c.ts);
    std::string s = test::sp3Header({"G01"}, 1, "2019  4 12  0  0  0.00000000", 900.0, c.ts);
    s += "*  2019  4 12  0  0  0.00000000\n" + test::pLine("G01", 15000.0, 15000.0, 15000.0, 1.0) + "\nEOF\n";
    const auto f = parseSp3(s, "ts.sp3");
    EXPECT_EQ(f.header.timeSystemText, c.ts);
    EXPECT_EQ(f.epochs.front().time - gpst, c.gpstMinusReadingS);
    EXPECT_EQ(f.header.firstEpoch, f.epochs.front().time);
  }
}

TEST(Sp3Reader, UnknownSystemsAreSkippedAndCounted) {
  std::string s = test::sp3Header({"G01", "X05"}, 1, "2019  4 12  0  0  0.00000000", 900.0);
  s += "*  2019  4 12  0  0  0.00000000\n";
  s += test::pLine("G01", 15000.0, 15000.0, 15000.0, 1.0) + "\n";
  s += test::pLine("X05", 1.0, 2.0, 3.0, 1.0) + "\n";
  s += "VX05      1.000000      2.000000      3.000000      4.000000\nEOF\n";
  const auto f = parseSp3(s, "x.sp3");
  EXPECT_EQ(f.skippedRecords.at('X'), 2u);
  ASSERT_EQ(f.epochs.front().records.size(), 1u);
  EXPECT_EQ(f.epochs.front().records.front().sat.str(), "G01");
}

TEST(Sp3Corrupt, EmptyFileDirectoryAndMissingFile) {
  TempDir dir;
  expectInputError([&] { readSp3(dir.write("empty.sp3", "")); }, 1, "empty file");
  expectInputError([&] { readSp3(dir.write("blank.sp3", "\n  \n\r\n")); }, 1, "empty file");
  expectInputError([&] { readSp3(dir.path()); }, 0, "is a directory");
  expectInputError([&] { readSp3(dir.path() / "absent.sp3"); }, 0, "cannot open");
  // Half of a gzip stream.
  std::string gz = "\x1f\x8b\x08\x00\x00\x00\x00\x00\x00\x03";
  gz += "garbage";
  expectInputError([&] { readSp3(dir.write("bad.sp3.gz", gz)); }, 0, "gzip");
  // Not SP3 at all.
  expectInputError([&] { readSp3(dir.write("text.sp3", "hello world\n")); }, 1, "expected an SP3 header line");
}

TEST(Sp3Corrupt, TruncatedLineInsideTheFile) {
  auto ls = lines(smallFile());
  const std::size_t idx = ls.size() - 4; // a P record of the last epoch
  ASSERT_EQ(ls[idx][0], 'P');
  ls[idx] = ls[idx].substr(0, 30);
  expectInputError([&] { parseSp3(joinLines(ls), "t.sp3"); }, idx + 1, "P record too short");
  // The same cut as the last bytes of the file is a truncated file: recovered.
  ls.resize(idx + 1);
  std::string text = joinLines(ls);
  text.pop_back();
  const auto f = parseSp3(text, "t.sp3");
  EXPECT_EQ(f.epochs.size(), 4u);
  EXPECT_EQ(f.epochs.back().records.size(), 0u);
  EXPECT_TRUE(hasWarning(f, "file ends inside this line"));
}

TEST(Sp3Corrupt, LettersInNumbers) {
  auto ls = lines(smallFile());
  std::size_t idx = 0;
  while (ls[idx][0] != 'P') {
    ++idx;
  }
  auto bad = ls;
  bad[idx].replace(10, 3, "1a2");
  expectInputError([&] { parseSp3(joinLines(bad), "l.sp3"); }, idx + 1, "X coordinate, km) in columns 5-18");
  bad = ls;
  bad[idx].replace(50, 3, "x.y");
  expectInputError([&] { parseSp3(joinLines(bad), "l.sp3"); }, idx + 1, "clock, us) in columns 47-60");
  bad = ls;
  bad[idx].replace(20, 12, "         nan");
  expectInputError([&] { parseSp3(joinLines(bad), "l.sp3"); }, idx + 1, "Y coordinate");
  bad = ls;
  bad[idx - 1] = "*  2019  4 12  0 OO  0.00000000";
  expectInputError([&] { parseSp3(joinLines(bad), "l.sp3"); }, idx, "expected an epoch line");
  bad = ls;
  bad[idx - 1] = "*  2019 13 12  0  0  0.00000000";
  expectInputError([&] { parseSp3(joinLines(bad), "l.sp3"); }, idx, "impossible date");
  bad = ls;
  bad[idx].replace(1, 3, "G?1");
  expectInputError([&] { parseSp3(joinLines(bad), "l.sp3"); }, idx + 1, "satellite id");
  bad = ls;
  bad[1].replace(26, 5, "abcde");
  expectInputError([&] { parseSp3(joinLines(bad), "l.sp3"); }, 2, "epoch interval");
  bad = ls;
  bad[2].replace(3, 3, " x3");
  expectInputError([&] { parseSp3(joinLines(bad), "l.sp3"); }, 3, "number of satellites");
}

TEST(Sp3Corrupt, EpochsOutOfOrder) {
  auto ls = lines(smallFile());
  std::vector<std::size_t> epochLines;
  for (std::size_t i = 0; i < ls.size(); ++i) {
    if (ls[i][0] == '*') {
      epochLines.push_back(i);
    }
  }
  ASSERT_EQ(epochLines.size(), 4u);
  std::swap(ls[epochLines[1]], ls[epochLines[2]]); // 00:30 before 00:15
  expectInputError([&] { parseSp3(joinLines(ls), "o.sp3"); }, epochLines[2] + 1, "is earlier than the previous epoch");
}

TEST(Sp3Corrupt, DuplicateEpochsMergeLaterWins) {
  auto ls = lines(smallFile());
  // Repeat the second epoch block with different values for G02.
  std::vector<std::string> out;
  std::vector<std::string> block;
  int epoch = -1;
  for (const auto& l : ls) {
    if (l[0] == '*') {
      ++epoch;
    }
    if (epoch == 1) {
      block.push_back(l);
    }
    if (epoch == 2 && !block.empty()) {
      out.push_back(block[0]);
      out.push_back(test::pLine("G02", 1.0e4 + 0.5, 2.0e4, 7.0e3, 1.0));
      block.clear();
    }
    out.push_back(l);
  }
  const auto f = parseSp3(joinLines(out), "d.sp3");
  ASSERT_EQ(f.epochs.size(), 4u);
  const auto* g02 = find(f.epochs[1], "G02");
  ASSERT_NE(g02, nullptr);
  EXPECT_NEAR(g02->positionM.x(), 1.0e7 + 500.0, 1e-6);
  EXPECT_EQ(f.epochs[1].records.size(), 3u);
  EXPECT_TRUE(hasWarning(f, "repeated; its records were merged"));
}

TEST(Sp3Corrupt, NulBytes) {
  auto ls = lines(smallFile());
  std::size_t c = 0;
  while (ls[c].rfind("/*", 0) != 0) {
    ++c;
  }
  auto withNul = ls;
  withNul[c] += std::string("\0\0\0 comment", 11);
  const auto f = parseSp3(joinLines(withNul), "n.sp3");
  EXPECT_EQ(f.epochs.size(), 4u);
  EXPECT_NE(f.header.comments.back().find("\\x00\\x00\\x00 comment"), std::string::npos) << f.header.comments.back();
  // A NUL inside a number is an error, reported without the NUL.
  std::size_t p = c;
  while (ls[p][0] != 'P') {
    ++p;
  }
  auto bad = ls;
  bad[p][12] = '\0';
  expectInputError([&] { parseSp3(joinLines(bad), "n.sp3"); }, p + 1, "X coordinate");
}

TEST(Sp3Corrupt, HeaderProblems) {
  const std::string good = smallFile();
  auto ls = lines(good);
  // No epoch at all.
  {
    std::vector<std::string> head;
    for (const auto& l : ls) {
      if (l[0] == '*') {
        break;
      }
      head.push_back(l);
    }
    expectInputError([&] { parseSp3(joinLines(head), "h.sp3"); }, head.size(), "no epoch line");
  }
  // Unknown time system.
  {
    auto bad = ls;
    for (auto& l : bad) {
      if (l.rfind("%c M", 0) == 0) {
        l.replace(9, 3, "XYZ");
        break;
      }
    }
    expectInputError([&] { parseSp3(joinLines(bad), "h.sp3"); }, 13, "unknown time system 'XYZ'");
  }
  // More satellites declared than listed.
  {
    auto bad = ls;
    bad[2].replace(3, 3, " 40");
    expectInputError([&] { parseSp3(joinLines(bad), "h.sp3"); }, 3, "declares 40 satellites but the '+' lines list 3");
  }
  // A record before the first epoch.
  {
    auto bad = ls;
    std::size_t e = 0;
    while (bad[e][0] != '*') {
      ++e;
    }
    bad.insert(bad.begin() + static_cast<std::ptrdiff_t>(e), test::pLine("G01", 1e4, 1e4, 1e4, 0.0));
    expectInputError([&] { parseSp3(joinLines(bad), "h.sp3"); }, e + 1, "record before the first epoch");
  }
  // Unexpected line in the body.
  {
    auto bad = ls;
    bad.insert(bad.end() - 1, "Q this is not SP3");
    expectInputError([&] { parseSp3(joinLines(bad), "h.sp3"); }, bad.size() - 1, "unexpected line");
  }
  // Bad version letter and bad P/V flag.
  {
    auto bad = ls;
    bad[0][1] = 'z';
    expectInputError([&] { parseSp3(joinLines(bad), "h.sp3"); }, 1, "'#a', '#b', '#c' or '#d'");
    bad = ls;
    bad[0][2] = 'Q';
    expectInputError([&] { parseSp3(joinLines(bad), "h.sp3"); }, 1, "column 3");
  }
}

TEST(Sp3Corrupt, ImplausibleAndZeroPositionsAreMissing) {
  auto ls = lines(smallFile());
  std::size_t p = 0;
  while (ls[p][0] != 'P') {
    ++p;
  }
  ls[p] = test::pLine("G01", 0.0, 0.0, 0.0, 999999.999999);
  ls[p + 1] = test::pLine("G02", 100.0, 200.0, 300.0, 1.0); // 374 km from the geocentre
  const auto f = parseSp3(joinLines(ls), "z.sp3");
  EXPECT_FALSE(f.epochs[0].records[0].hasPosition);
  EXPECT_FALSE(f.epochs[0].records[1].hasPosition);
  EXPECT_TRUE(f.epochs[0].records[2].hasPosition);
  EXPECT_EQ(f.missingPositions, 2u);
  EXPECT_TRUE(hasWarning(f, "implausible distance"));
}

TEST(Sp3Corrupt, CrLfLineEndings) {
  std::string text = smallFile();
  std::string crlf;
  for (char c : text) {
    if (c == '\n') {
      crlf += '\r';
    }
    crlf += c;
  }
  const auto a = parseSp3(text, "a.sp3");
  const auto b = parseSp3(crlf, "b.sp3");
  ASSERT_EQ(b.epochs.size(), a.epochs.size());
  EXPECT_EQ(b.epochs[3].records[2].positionM, a.epochs[3].records[2].positionM);
  EXPECT_TRUE(b.warnings.empty());
}
