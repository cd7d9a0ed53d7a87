// The terrain model against closed-form surfaces, with holes and edges.
#include "gnssray/core/error.hpp"
#include "gnssray/voxel/terrain.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <random>

using namespace gnssray;

namespace {

// Zurich-like origin; the terrain grid is in the ENU frame of this point.
const Geodetic kOrigin{47.3769, 8.5417, 450.0};

// Geodetic position whose foot-point ENU (see terrain.hpp) is (e, n), at height h: found by
// iteration against the model's own footEnu, which is tested separately below.
Geodetic atFoot(const TerrainModel& probe, double e, double n, double h) {
  const EnuFrame enu(kOrigin);
  Eigen::Vector2d guess(e, n);
  Geodetic g;
  for (int it = 0; it < 6; ++it) {
    g = ecefToGeodetic(enu.toEcef({guess.x(), guess.y(), 0.0}));
    guess += Eigen::Vector2d(e, n) - probe.footEnu(g.latDeg, g.lonDeg);
  }
  g.heightM = h;
  return g;
}

using Surface = std::function<double(double e, double n)>;

// Ground points of a surface (ellipsoidal height relative to the origin height) on an
// `cols` x `rows` grid of cells from cell (e0, n0), `perCell` points placed symmetrically about
// each cell centre, skipping cells where `hole` is true.
TerrainModel buildSurface(const Surface& f, int e0, int n0, int cols, int rows, double cell,
                          const std::function<bool(int, int)>& hole, int perCellSide = 2) {
  const TerrainModel probe(kOrigin, cell, 0, 0, 1, 1, {0.0F}, {1});
  TerrainBuilder b(EnuFrame(kOrigin), cell, 97); // small staging: many flushes
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      if (hole(c, r)) {
        continue;
      }
      for (int a = 0; a < perCellSide; ++a) {
        for (int d = 0; d < perCellSide; ++d) {
          const double e = (e0 + c + (a + 0.5) / perCellSide) * cell;
          const double n = (n0 + r + (d + 0.5) / perCellSide) * cell;
          b.add(atFoot(probe, e, n, kOrigin.heightM + f(e, n)));
        }
      }
    }
  }
  return b.build();
}

} // namespace

TEST(Terrain, FootEnuIsTheEnuOfThePointAtTheOriginHeight) {
  const TerrainModel probe(kOrigin, 1.0, 0, 0, 1, 1, {0.0F}, {1});
  const EnuFrame enu(kOrigin);
  const Geodetic g{47.38, 8.55, 1234.0};
  const Eigen::Vector3d truth = enu.toEnu(geodeticToEcef({g.latDeg, g.lonDeg, kOrigin.heightM}));
  const Eigen::Vector2d got = probe.footEnu(g.latDeg, g.lonDeg);
  EXPECT_NEAR(got.x(), truth.x(), 1e-9);
  EXPECT_NEAR(got.y(), truth.y(), 1e-9);
}

TEST(Terrain, PlaneWithHolesIsReproduced) {
  // A tilted plane is linear in (e, n): the row/column interpolation and the bilinear query are
  // exact for it, so the only error is float storage of heights (< 1e-5 m at these values).
  const Surface plane = [](double e, double n) { return 10.0 + 0.1 * e - 0.05 * n; };
  const auto hole = [](int c, int r) {
    const bool disc = (c - 20) * (c - 20) + (r - 15) * (r - 15) < 36; // enclosed hole
    const bool notch = r >= 25 && c >= 35;                            // corner without points
    return disc || notch;
  };
  const TerrainModel t = buildSurface(plane, -20, -10, 40, 30, 1.0, hole);
  ASSERT_EQ(t.columns(), 40U);
  ASSERT_EQ(t.rows(), 30U);
  EXPECT_EQ(t.firstCellEast(), -20);
  EXPECT_EQ(t.firstCellNorth(), -10);
  std::size_t holes = 0;
  for (int r = 0; r < 30; ++r) {
    for (int c = 0; c < 40; ++c) {
      holes += hole(c, r);
    }
  }
  EXPECT_EQ(t.measuredCount(), 40U * 30U - holes);
  // Cell values inside the disc (enclosed along rows and columns) are exact.
  for (int r = 0; r < 30; ++r) {
    for (int c = 0; c < 40; ++c) {
      const std::size_t n = static_cast<std::size_t>(r) * 40 + static_cast<std::size_t>(c);
      EXPECT_EQ(t.cellMeasured(c, r), !hole(c, r)) << n;
      if (!(r >= 25 && c >= 35)) {
        EXPECT_NEAR(t.cellHeight(c, r), plane(-20 + c + 0.5, -10 + r + 0.5), 1e-4) << c << "," << r;
      }
    }
  }
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ue(-19.5, 14.5), un(-9.5, 14.5);
  const TerrainModel probe(kOrigin, 1.0, 0, 0, 1, 1, {0.0F}, {1});
  for (int k = 0; k < 500; ++k) {
    const double e = ue(rng), n = un(rng);
    const Geodetic g = atFoot(probe, e, n, 0.0);
    const auto s = t.heightAt(g.latDeg, g.lonDeg);
    ASSERT_TRUE(s);
    EXPECT_NEAR(s->heightM, kOrigin.heightM + plane(e, n), 1e-4) << e << "," << n;
    const int c = static_cast<int>(std::floor(e)) + 20, r = static_cast<int>(std::floor(n)) + 10;
    EXPECT_EQ(s->measured, !hole(c, r));
  }
}

TEST(Terrain, SteepSlopeAndOneSidedEdges) {
  // A 45-degree slope at 0.5 m cells. In the notch (no points to the east or north), filled
  // cells take their one-sided neighbours' values: constant extrapolation, so their error is
  // at most the slope times the distance to the nearest measured cell.
  const double cell = 0.5;
  const Surface slope = [](double e, double) { return e; };
  const auto notch = [](int c, int r) { return c >= 30 && r >= 30; };
  const TerrainModel t = buildSurface(slope, 0, 0, 40, 40, cell, notch, 3);
  for (int r = 0; r < 40; ++r) {
    for (int c = 0; c < 40; ++c) {
      const float h = t.cellHeight(c, r);
      const double truth = slope((c + 0.5) * cell, 0.0);
      if (!notch(c, r)) {
        EXPECT_NEAR(h, truth, 1e-4);
      } else {
        const double nearest = std::min(c - 29, r - 29) * cell; // distance to measured cells
        EXPECT_LE(std::abs(h - truth), (c - 29) * cell + 1e-4) << c << "," << r << " nearest " << nearest;
        EXPECT_TRUE(std::isfinite(h));
      }
    }
  }
}

TEST(Terrain, CurvedSurfaceInHoleWithinInterpolationBound) {
  // Paraboloid h = (e^2 + n^2) / 50: linear interpolation over a span L errs by at most
  // max|h''| L^2 / 8 = (2/50) L^2 / 8; the hole spans at most 9 cells + 1. The measured cells
  // themselves are means of 2 x 2 points at +/-0.25 m about the centre, biased by
  // h'' * 0.25^2 / 2 per axis = 0.0025 m.
  const Surface bowl = [](double e, double n) { return (e * e + n * n) / 50.0; };
  const auto hole = [](int c, int r) { return c >= 10 && c < 19 && r >= 10 && r < 19; };
  const TerrainModel t = buildSurface(bowl, -15, -15, 30, 30, 1.0, hole);
  const double bound = (2.0 / 50.0) * 10.0 * 10.0 / 8.0 + 0.0025 + 1e-5;
  for (int r = 10; r < 19; ++r) {
    for (int c = 10; c < 19; ++c) {
      const double truth = bowl(-15 + c + 0.5, -15 + r + 0.5);
      EXPECT_NEAR(t.cellHeight(c, r), truth, bound);
    }
  }
}

TEST(Terrain, OutsideTheExtentIsNullopt) {
  const Surface flat = [](double, double) { return 2.0; };
  const TerrainModel t = buildSurface(flat, 0, 0, 10, 10, 1.0, [](int, int) { return false; });
  EXPECT_TRUE(t.heightAtEnu(0.01, 0.01));
  EXPECT_TRUE(t.heightAtEnu(9.99, 9.99));
  EXPECT_FALSE(t.heightAtEnu(-0.01, 5.0));
  EXPECT_FALSE(t.heightAtEnu(5.0, 10.01));
  EXPECT_FALSE(t.heightAt(0.0, 0.0)); // the other side of the world
  EXPECT_FALSE(t.heightAt(std::nan(""), 8.5));
  EXPECT_FALSE(TerrainModel().heightAt(kOrigin.latDeg, kOrigin.lonDeg));
  const auto s = t.heightAtEnu(9.99, 0.01);
  ASSERT_TRUE(s);
  EXPECT_NEAR(s->heightM, kOrigin.heightM + 2.0, 1e-5);
  EXPECT_TRUE(s->measured);
  // The extent's corners, converted back to foot ENU, are the grid corners.
  const auto box = t.boundsLatLon();
  const Eigen::Vector2d lo = t.footEnu(box[0], box[1]);
  EXPECT_NEAR(lo.x(), 0.0, 0.05); // lat/lon box of a grid square: corners within cm at 10 m
  EXPECT_NEAR(lo.y(), 0.0, 0.05);
}

TEST(Terrain, RandomPointsGiveCellMeans) {
  // Random ground points within each cell of a plane: the cell value is the mean of the
  // points' heights, i.e. the plane at their centroid, within |grad| * |centroid - centre|.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const TerrainModel probe(kOrigin, 1.0, 0, 0, 1, 1, {0.0F}, {1});
  TerrainBuilder a(EnuFrame(kOrigin), 1.0, 50), b(EnuFrame(kOrigin), 1.0, 1 << 20);
  std::vector<double> sum(25, 0.0);
  std::vector<int> count(25, 0);
  for (int k = 0; k < 2000; ++k) {
    const double e = 5.0 * u(rng), n = 5.0 * u(rng);
    const double h = 3.0 + 0.2 * e + 0.3 * n + 0.05 * (u(rng) - 0.5);
    const Geodetic g = atFoot(probe, e, n, kOrigin.heightM + h);
    (k % 3 ? a : b).add(g); // split over two builders, merged below
    const int cell = static_cast<int>(std::floor(n)) * 5 + static_cast<int>(std::floor(e));
    sum[static_cast<std::size_t>(cell)] += h;
    ++count[static_cast<std::size_t>(cell)];
  }
  a.merge(std::move(b));
  const TerrainModel t = a.build();
  ASSERT_EQ(t.cellCount(), 25U);
  for (std::size_t c = 0; c < 25; ++c) {
    // Fixed-point sums at 0.1 mm: each point rounds by at most 0.05 mm.
    EXPECT_NEAR(t.cellHeight(c % 5, c / 5), sum[c] / count[c], 1e-4) << c;
  }
}

TEST(Terrain, RejectsInconsistentArrays) {
  EXPECT_THROW(TerrainModel(kOrigin, 1.0, 0, 0, 2, 2, {0, 0, 0}, {1, 1, 1, 1}), Error);
  EXPECT_THROW(TerrainModel(kOrigin, 1.0, 0, 0, 1, 1, {std::nanf("")}, {1}), Error);
  EXPECT_THROW(TerrainModel(kOrigin, 1.0, 0, 0, 1, 1, {0}, {2}), Error);
  EXPECT_THROW(TerrainModel(kOrigin, 0.0, 0, 0, 1, 1, {0}, {1}), Error);
  TerrainBuilder b(EnuFrame(kOrigin), 1.0);
  b.add({kOrigin.latDeg, kOrigin.lonDeg, kOrigin.heightM});
  b.add({kOrigin.latDeg + 5.0, kOrigin.lonDeg, kOrigin.heightM + 7.0}); // 550 km north
  // Sparse storage: two measured cells, whatever the 550 km extent between them.
  const TerrainModel far = b.build();
  EXPECT_EQ(far.measuredCount(), 2U);
  EXPECT_GT(far.cellCount(), 500'000U);
  EXPECT_LT(far.memoryBytes(), 200U);
  const auto s = far.heightAt(kOrigin.latDeg + 5.0, kOrigin.lonDeg);
  ASSERT_TRUE(s);
  EXPECT_TRUE(s->measured);
  EXPECT_NEAR(s->heightM, kOrigin.heightM + 7.0, 1e-3);
}

// The dense two-pass fill the sparse model must reproduce bit for bit: every unknown cell gets
// row then column estimates (two-sided linear, else one-sided inverse distance) from the known
// cells of the previous pass, all in the same float/double arithmetic.
std::vector<float> denseFill(const std::vector<double>& measured, const std::vector<bool>& known0, int cols, int rows) {
  std::vector<double> value = measured;
  std::vector<bool> known = known0;
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<double> next = value;
    std::vector<bool> nextKnown = known;
    for (int r = 0; r < rows; ++r) {
      for (int c = 0; c < cols; ++c) {
        if (known[r * cols + c]) {
          continue;
        }
        float twoWv = 0, twoW = 0, oneWv = 0, oneW = 0;
        const auto line = [&](int pos, int count, auto at) {
          int p = pos - 1, q = pos + 1;
          while (p >= 0 && !known[at(p)])
            --p;
          while (q < count && !known[at(q)])
            ++q;
          const bool hp = p >= 0, hn = q < count;
          if (hp && hn) {
            const double span = q - p;
            const double v = (value[at(p)] * (q - pos) + value[at(q)] * (pos - p)) / span;
            twoWv += static_cast<float>(v / span);
            twoW += static_cast<float>(1.0 / span);
          } else if (hp) {
            oneWv += static_cast<float>(value[at(p)] / (pos - p));
            oneW += static_cast<float>(1.0 / (pos - p));
          } else if (hn) {
            oneWv += static_cast<float>(value[at(q)] / (q - pos));
            oneW += static_cast<float>(1.0 / (q - pos));
          }
        };
        line(c, cols, [&](int x) { return r * cols + x; });
        line(r, rows, [&](int y) { return y * cols + c; });
        if (twoW > 0) {
          next[r * cols + c] = static_cast<double>(twoWv) / twoW, nextKnown[r * cols + c] = true;
        } else if (oneW > 0) {
          next[r * cols + c] = static_cast<double>(oneWv) / oneW, nextKnown[r * cols + c] = true;
        }
      }
    }
    value = next;
    known = nextKnown;
  }
  return {value.begin(), value.end()};
}

TEST(Terrain, SparseFillEqualsDenseTwoPassFill) {
  // Scattered measured cells (8 %) over a 60 x 45 extent, random heights: most cells are filled,
  // many in rows and columns without any measured cell (second pass). Exact equality: the
  // sparse model must do the same arithmetic as the dense fill (numbers must not move).
  const int cols = 60, rows = 45;
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<double> value(cols * rows, 0.0);
  std::vector<bool> known(cols * rows, false);
  std::vector<TerrainCell> cells;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const bool corner = (r == 0 && c == 0) || (r == rows - 1 && c == cols - 1);
      if (corner || (u(rng) < 0.08 && r % 7 != 3 && c % 9 != 4)) {
        value[r * cols + c] = 100.0 * u(rng);
        known[r * cols + c] = true;
        cells.push_back({static_cast<std::uint32_t>(c), static_cast<std::uint32_t>(r), value[r * cols + c]});
      }
    }
  }
  const auto truth = denseFill(value, known, cols, rows);
  const TerrainModel t(kOrigin, 1.0, -30, -20, cols, rows, cells);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      ASSERT_EQ(t.cellHeight(c, r), truth[r * cols + c]) << c << "," << r;
      ASSERT_EQ(t.cellMeasured(c, r), known[r * cols + c]);
    }
  }
}

// The grid query is heightAtEnu at every point, bit for bit: over a terrain with holes and an
// unmeasured corner, with grids coarser and finer than the cells (the coarsest so coarse that
// the cell table is not used, and a grid going west and north, which takes the point-by-point
// path too), reaching past the extent on every side (NaN there, as nullopt).
TEST(Terrain, GridQueryEqualsThePointQueryBitForBit) {
  const Surface bumpy = [](double e, double n) { return 3.0 + 0.2 * e + std::sin(0.3 * n) * std::cos(0.2 * e); };
  const auto hole = [](int c, int r) { return (c - 12) * (c - 12) + (r - 9) * (r - 9) < 20 || (r > 20 && c > 25); };
  const TerrainModel t = buildSurface(bumpy, -15, -12, 32, 26, 1.5, hole, 1);
  struct Grid {
    double west, north, step;
    std::uint32_t width, height;
  };
  for (const Grid& g :
       {Grid{-30.3, 30.1, 0.5, 160, 150}, Grid{-24.0, 27.0, 1.5, 32, 26}, Grid{-40.7, 35.2, 3.1, 30, 28},
        Grid{-5.0, 5.0, 0.01, 700, 650}, Grid{-30.0, 30.0, 12.0, 6, 6}, Grid{20.0, -20.0, -1.3, 40, 35}}) {
    const std::vector<double> grid = t.heightsAtEnuGrid(g.west, g.north, g.step, g.width, g.height);
    ASSERT_EQ(grid.size(), std::size_t{g.width} * g.height);
    std::size_t inside = 0;
    for (std::uint32_t row = 0; row < g.height; ++row) {
      for (std::uint32_t col = 0; col < g.width; ++col) {
        const auto one = t.heightAtEnu(g.west + (col + 0.5) * g.step, g.north - (row + 0.5) * g.step);
        const double got = grid[std::size_t{row} * g.width + col];
        if (!one) {
          EXPECT_TRUE(std::isnan(got)) << "col " << col << " row " << row;
          continue;
        }
        ++inside;
        ASSERT_EQ(got, one->heightM) << "step " << g.step << " col " << col << " row " << row;
      }
    }
    EXPECT_GT(inside, 0U);
  }
  EXPECT_TRUE(TerrainModel().heightsAtEnuGrid(0, 0, 1, 3, 3).size() == 9);
}
