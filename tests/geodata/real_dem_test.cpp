// The real DEM of tests/geodata/data (SRTMGL3, public domain; see its README) through the real
// nytr-heightmap and nytr-info: the degrees-to-metres spacing against the ellipsoid's radii of
// curvature (and those against tabulated lengths of a degree), the no-data count against the file's
// own text, every height against the text, and the georeference.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "heightmap/nyh.h"
#include "nytr_test.h"

using namespace nytr;
using namespace nytr::test;

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

// Metres per degree of latitude and of longitude at geodetic latitude φ on WGS 84, written here
// from the textbook formulas (M = a(1-e²)/(1-e² sin²φ)^{3/2}, N = a/(1-e² sin²φ)^{1/2}), not taken from
// nytr-heightmap.
std::pair<double, double> wgs84_metres_per_degree(double lat_deg) {
  const double a = 6378137.0, f = 1.0 / 298.257223563, e2 = f * (2 - f);
  const double s = std::sin(lat_deg * kDeg), w = 1 - e2 * s * s;
  return {a * (1 - e2) / std::pow(w, 1.5) * kDeg, a / std::sqrt(w) * std::cos(lat_deg * kDeg) * kDeg};
}

struct AsciiGrid {
  int ncols = 0, nrows = 0;
  double xll = 0, yll = 0, cell = 0, nodata = 0;
  std::vector<double> values;  // row 0 = north, as in the file
};

AsciiGrid read_ascii_grid(const std::string& path) {
  std::istringstream in(slurp(path));
  AsciiGrid g;
  std::string key;
  in >> key >> g.ncols >> key >> g.nrows >> key >> g.xll >> key >> g.yll >> key >> g.cell >> key >> g.nodata;
  double v;
  while (in >> v) g.values.push_back(v);
  return g;
}

const std::string kDem = "tests/geodata/data/srtmgl3_indian_peaks.asc";

}  // namespace

TEST(RealDem, TheTestFormulaReproducesTabulatedDegreeLengths) {
  // Lengths of a degree on WGS 84 as tabulated (e.g. the NGA/NIMA TR8350.2 values): at 40°,
  // 111 034.6 m of latitude and 85 393.8 m of longitude; at the equator 110 574.3 m and 111 319.5 m.
  auto [lat40, lon40] = wgs84_metres_per_degree(40.0);
  EXPECT_NEAR(lat40, 111034.6, 1.0);
  EXPECT_NEAR(lon40, 85393.8, 1.0);
  auto [lat0, lon0] = wgs84_metres_per_degree(0.0);
  EXPECT_NEAR(lat0, 110574.3, 1.0);
  EXPECT_NEAR(lon0, 111319.5, 1.0);
}

TEST(RealDem, SrtmTileThroughNytrHeightmap) {
  ScratchDir dir;
  const std::string dem = source_dir() + "/" + kDem;
  ToolRun r = run_tool(NYTR_HEIGHTMAP_BIN, {dem, "-o", dir / "dem.nyh", "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const AsciiGrid grid = read_ascii_grid(dem);
  ASSERT_EQ(grid.ncols, 144);
  ASSERT_EQ(grid.nrows, 44);
  ASSERT_EQ(grid.values.size(), size_t(144 * 44));
  heightmap::HeightmapFile f = heightmap::HeightmapFile::open(dir / "dem.nyh");
  ASSERT_EQ(f.width(), 144u);
  ASSERT_EQ(f.height(), 44u);
  const heightmap::Georeference& g = f.georeference();

  // Georeference: geographic WGS 84, the south-west sample at the centre of the lower-left pixel.
  EXPECT_TRUE(g.geographic);
  EXPECT_FALSE(g.pixel_is_point);
  EXPECT_NE(g.crs_wkt.find("WGS 84"), std::string::npos);
  EXPECT_NEAR(g.origin_x, grid.xll + 0.5 * grid.cell, 1e-12);
  EXPECT_NEAR(g.origin_y, grid.yll + 0.5 * grid.cell, 1e-12);
  EXPECT_NEAR(g.step_x, grid.cell, 1e-15);
  EXPECT_NEAR(g.step_y, grid.cell, 1e-15);

  // Degrees to metres at the grid's centre latitude (SPEC.md: spacing_y = step M(φ) π/180,
  // spacing_x = step N(φ) cos φ π/180).
  const double lat_c = g.origin_y + 0.5 * 43 * grid.cell;
  EXPECT_NEAR(lat_c, 40.19208333, 1e-6);
  auto [m_lat, m_lon] = wgs84_metres_per_degree(lat_c);
  EXPECT_NEAR(g.spacing_y_m, grid.cell * m_lat, 1e-6);
  EXPECT_NEAR(g.spacing_x_m, grid.cell * m_lon, 1e-6);
  // 3 arc seconds at 40.19° N: about 92.53 m north-south, 70.96 m east-west (cos φ shrinks it).
  EXPECT_NEAR(g.spacing_y_m, 92.53, 0.01);
  EXPECT_NEAR(g.spacing_x_m, 70.96, 0.01);

  // No-data: the file's value (0) marks holes; the void-filled tile has as many as the text has
  // zeros, which is none.
  const size_t zeros = size_t(std::count(grid.values.begin(), grid.values.end(), grid.nodata));
  EXPECT_EQ(f.sample_count() - f.valid_count(), zeros);
  EXPECT_EQ(zeros, 0u);
  // Every height is the text's, rows flipped (the .nyh's row 0 is the south).
  for (uint32_t y = 0; y < 44; ++y)
    for (uint32_t x = 0; x < 144; ++x)
      ASSERT_EQ(f.heights()[y * 144 + x], float(grid.values[(43 - y) * 144 + x])) << x << "," << y;
  EXPECT_EQ(f.height_min(), 2186.f);
  EXPECT_EQ(f.height_max(), 3326.f);

  // A no-data value that occurs in the data: exactly those samples become holes.
  ToolRun r2 = run_tool(NYTR_HEIGHTMAP_BIN, {dem, "-o", dir / "holes.nyh", "--nodata", "2500", "-q"});
  ASSERT_EQ(r2.code, 0) << r2.err;
  heightmap::HeightmapFile h = heightmap::HeightmapFile::open(dir / "holes.nyh");
  const size_t n2500 = size_t(std::count(grid.values.begin(), grid.values.end(), 2500.0));
  EXPECT_GT(n2500, 10u);
  EXPECT_EQ(h.sample_count() - h.valid_count(), n2500);
  for (uint32_t y = 0; y < 44; ++y)
    for (uint32_t x = 0; x < 144; ++x)
      EXPECT_EQ(h.is_nodata(y * 144 + x), grid.values[(43 - y) * 144 + x] == 2500.0) << x << "," << y;

  // nytr-info reports the same.
  ToolRun info = run_tool(NYTR_INFO_BIN, {dir / "holes.nyh"});
  ASSERT_EQ(info.code, 0) << info.err;
  EXPECT_NE(info.out.find("size:         144 x 44 samples"), std::string::npos) << info.out;
  EXPECT_NE(info.out.find("no-data:      " + std::to_string(n2500) + " of 6336 samples"), std::string::npos)
      << info.out;
  EXPECT_NE(info.out.find("CRS:          WGS 84 (GEOGCRS), geographic"), std::string::npos) << info.out;
}
