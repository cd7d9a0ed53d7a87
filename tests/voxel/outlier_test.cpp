// One stray point must not decide the size of the job (issue 17): fusa.laz rewritten as LAS with
// one ground point moved 8 km east and 30 km north, voxelized by the CLI in child processes whose
// peak memory is measured by wait4 (ru_maxrss of that child alone).
#include "gnssray/lidar/point_cloud.hpp"
#include "gnssray/voxel/voxel_map.hpp"
#include "lidar/las_writer.hpp"
#include "test_config.hpp"

#include "support/temp_dir.hpp"

#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <regex>
#include <sstream>

namespace gnssray {
namespace {

#ifdef GNSSRAY_CLI

struct CliRun {
  std::uint64_t peakBytes = 0; // of the child, from wait4
  std::string out, err;
};

// Runs the CLI with stdout and stderr to files; fails the test on a non-zero exit.
CliRun runCli(const std::vector<std::string>& args, const std::filesystem::path& dir, const std::string& tag) {
  const auto outPath = dir / (tag + ".out"), errPath = dir / (tag + ".err");
  const pid_t pid = fork();
  if (pid == 0) {
    const int o = open(outPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = open(errPath.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(o, 1);
    dup2(e, 2);
    std::vector<char*> argv;
    std::string exe = GNSSRAY_CLI;
    argv.push_back(exe.data());
    std::vector<std::string> copy = args;
    for (auto& a : copy) {
      argv.push_back(a.data());
    }
    argv.push_back(nullptr);
    execv(exe.c_str(), argv.data());
    _exit(127);
  }
  int status = 0;
  rusage ru{};
  wait4(pid, &status, 0, &ru);
  CliRun r;
  r.peakBytes = static_cast<std::uint64_t>(ru.ru_maxrss) * 1024;
  std::ifstream fo(outPath), fe(errPath);
  std::stringstream so, se;
  so << fo.rdbuf();
  se << fe.rdbuf();
  r.out = so.str();
  r.err = se.str();
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << tag << ": " << r.err;
  return r;
}

// fusa.laz as LAS 1.2 point format 1 at 1 cm, optionally with one ground point moved.
struct Survey {
  std::vector<test::TestPoint> points;
  test::LasSpec spec;
  std::string wkt;
  std::size_t moved = 0; // index of the ground point moved
};

Survey readFusa() {
  auto reader = openPointCloud(test::sharedData() / "lidar/fusa.laz");
  Survey s;
  s.wkt = reader->info().crsWkt;
  const auto pts = readAllPoints(*reader);
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300);
  for (const auto& p : pts) {
    lo = lo.cwiseMin(Eigen::Vector3d(p.x, p.y, p.z));
  }
  s.spec.pointFormat = 1;
  s.spec.offset = {std::floor(lo.x()), std::floor(lo.y()), std::floor(lo.z())};
  for (const auto& p : pts) {
    test::TestPoint t;
    t.X = static_cast<std::int32_t>(std::llround((p.x - s.spec.offset[0]) / 0.01));
    t.Y = static_cast<std::int32_t>(std::llround((p.y - s.spec.offset[1]) / 0.01));
    t.Z = static_cast<std::int32_t>(std::llround((p.z - s.spec.offset[2]) / 0.01));
    t.classification = p.classification;
    t.returnNumber = std::max<std::uint8_t>(1, std::min<std::uint8_t>(p.returnNumber, 7));
    t.numberOfReturns = std::max<std::uint8_t>(t.returnNumber, std::min<std::uint8_t>(p.numberOfReturns, 7));
    t.intensity = p.intensity;
    s.points.push_back(t);
  }
  // A ground point in the middle of the file: not on the bounding box of the others.
  s.moved = s.points.size() / 2;
  while (s.points[s.moved].classification != 2) {
    ++s.moved;
  }
  return s;
}

std::uint64_t mibOf(const std::string& text, const std::string& label) {
  std::smatch m;
  if (!std::regex_search(text, m, std::regex(label + " ([0-9.]+) MiB"))) {
    ADD_FAILURE() << "no '" << label << "' in: " << text;
    return 0;
  }
  return static_cast<std::uint64_t>(std::stod(m[1]) * 1024 * 1024);
}

// Under AddressSanitizer a process's resident memory includes the shadow and the quarantine of
// freed blocks (a file read twice keeps its first pass there), so memory figures are compared in
// the normal build only; the other assertions hold in both.
#if defined(__SANITIZE_ADDRESS__) // GCC
constexpr bool kSanitized = true;
#elif defined(__has_feature) // clang
constexpr bool kSanitized = __has_feature(address_sanitizer);
#else
constexpr bool kSanitized = false;
#endif

void expectSameLayers(const VoxelMap& a, const VoxelMap& b) {
  EXPECT_EQ(a.frame.anchorEcef, b.frame.anchorEcef);
  ASSERT_EQ(a.layers.size(), b.layers.size());
  for (std::size_t l = 0; l < a.layers.size(); ++l) {
    EXPECT_EQ(a.layers[l].name, b.layers[l].name);
    const auto& x = a.layers[l].voxels;
    const auto& y = b.layers[l].voxels;
    ASSERT_EQ(x.bricks().size(), y.bricks().size()) << l;
    EXPECT_EQ(0, std::memcmp(x.bricks().data(), y.bricks().data(), x.bricks().size_bytes())) << l;
    EXPECT_TRUE(std::equal(x.counts().begin(), x.counts().end(), y.counts().begin(), y.counts().end())) << l;
  }
}

TEST(Outliers, OneStrayPointDoesNotDecideTheJob) {
  GNSSRAY_REQUIRE_SHARED("lidar/fusa.laz");
  if (!lazSupported()) {
    GTEST_SKIP() << "LAZ support not built";
  }
  const test::TempDir scratch;
  const auto& dir = scratch.path();
  Survey s = readFusa();
  test::writeBytes(dir / "clean.las", test::buildLas(s.spec, s.points));
  // 8 km east and 30 km north (the CRS is metric), as a mis-georeferenced echo would be.
  s.points[s.moved].X += 800'000;
  s.points[s.moved].Y += 3'000'000;
  test::writeBytes(dir / "stray.las", test::buildLas(s.spec, s.points));
  const auto voxelize = [&](const std::string& name, std::vector<std::string> extra) {
    std::vector<std::string> args{"voxelize", (dir / (name + ".las")).string(),
                                  "-o",       (dir / (name + ".gvx")).string(),
                                  "--crs",    s.wkt,
                                  "--quiet",  "--threads",
                                  "2"};
    args.insert(args.end(), extra.begin(), extra.end());
    return runCli(args, dir, name + (extra.empty() ? "" : "-kept"));
  };
  const CliRun clean = voxelize("clean", {});
  const CliRun stray = voxelize("stray", {});
  // Memory within 2x of the clean file's (the unfixed build peaked at 6.9 GB against 58 MB).
  if (!kSanitized) {
    EXPECT_LT(stray.peakBytes, 2 * clean.peakBytes) << clean.peakBytes << " vs " << stray.peakBytes;
  }
  // Exactly one outlier, one point, reported with its position about 31 km away.
  EXPECT_EQ(std::count(clean.out.begin(), clean.out.end(), '\n') + 1,
            std::count(stray.out.begin(), stray.out.end(), '\n'))
      << stray.out;
  EXPECT_NE(stray.out.find("outliers:    1 point at lat "), std::string::npos) << stray.out;
  EXPECT_NE(stray.out.find("left out"), std::string::npos);
  EXPECT_EQ(clean.out.find("outliers:"), std::string::npos) << clean.out;
  // The same building and foliage layers as the clean file, on the same anchor.
  const VoxelMap a = loadMap(dir / "clean.gvx");
  const VoxelMap b = loadMap(dir / "stray.gvx");
  expectSameLayers(a, b);
  EXPECT_EQ(a.terrain.measuredCount(), b.terrain.measuredCount());
  EXPECT_EQ(a.terrain.cellCount(), b.terrain.cellCount());

  // Kept: the far point is in the terrain, and memory still within 2x (sparse terrain).
  const CliRun kept = voxelize("stray", {"--keep-outliers"});
  if (!kSanitized) {
    EXPECT_LT(kept.peakBytes, 2 * clean.peakBytes) << clean.peakBytes << " vs " << kept.peakBytes;
  }
  EXPECT_NE(kept.out.find("kept (--keep-outliers)"), std::string::npos) << kept.out;
  const VoxelMap k = loadMap(dir / "stray.gvx");
  EXPECT_GT(k.terrain.cellCount(), 100'000'000U); // the 8 x 30 km extent, not stored
  std::smatch m;
  ASSERT_TRUE(std::regex_search(stray.out, m, std::regex("at lat ([-0-9.]+) lon ([-0-9.]+) h ([-0-9.]+) m")));
  const auto far = k.terrain.heightAt(std::stod(m[1]), std::stod(m[2]));
  ASSERT_TRUE(far);
  EXPECT_TRUE(far->measured);
  EXPECT_NEAR(far->heightM, std::stod(m[3]), 0.01); // one point: the cell mean is its height
  std::printf("peak memory: clean %.1f MiB, stray %.1f MiB, stray kept %.1f MiB\n", clean.peakBytes / 1048576.0,
              stray.peakBytes / 1048576.0, kept.peakBytes / 1048576.0);
}

TEST(Outliers, UnderstatedHeaderWarnsAndTheEstimateFollowsThePoints) {
  GNSSRAY_REQUIRE_SHARED("lidar/fusa.laz");
  if (!lazSupported()) {
    GTEST_SKIP() << "LAZ support not built";
  }
  const test::TempDir scratch;
  const auto& dir = scratch.path();
  const Survey s = readFusa();
  auto bytes = test::buildLas(s.spec, s.points);
  // Header bounds (max x, min x, max y, min y, max z, min z at byte 179) shrunk 10x about their
  // centre.
  for (int a = 0; a < 3; ++a) {
    double hi = 0, lo = 0;
    std::memcpy(&hi, bytes.data() + 179 + 16 * a, 8);
    std::memcpy(&lo, bytes.data() + 187 + 16 * a, 8);
    const double c = (hi + lo) / 2, h = (hi - lo) / 20;
    hi = c + h;
    lo = c - h;
    std::memcpy(bytes.data() + 179 + 16 * a, &hi, 8);
    std::memcpy(bytes.data() + 187 + 16 * a, &lo, 8);
  }
  test::writeBytes(dir / "small.las", bytes);
  const CliRun r = runCli({"voxelize", (dir / "small.las").string(), "-o", (dir / "small.gvx").string(), "--crs", s.wkt,
                           "--quiet", "--threads", "2"},
                          dir, "small");
  EXPECT_NE(r.err.find("header's bounds"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("disagree with its points'"), std::string::npos) << r.err;
  // Within 20 % of the child's measured peak, as the issue asks. Under AddressSanitizer the
  // child's resident memory includes the shadow and quarantine, which no estimate of gnssray's own
  // buffers can predict: only the warning is checked there.
  if (kSanitized) {
    GTEST_SKIP() << "estimate against peak not comparable under AddressSanitizer (warning checked)";
  }
  const double estimate = static_cast<double>(mibOf(r.out, "estimate"));
  EXPECT_NEAR(estimate, static_cast<double>(r.peakBytes), 0.2 * static_cast<double>(r.peakBytes)) << r.out;
  std::printf("estimate %.1f MiB, peak %.1f MiB\n", estimate / 1048576.0, r.peakBytes / 1048576.0);
}

#endif

} // namespace
} // namespace gnssray
