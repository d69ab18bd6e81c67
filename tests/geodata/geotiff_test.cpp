// nytr-render --geotiff: the written geotransform maps pixel corners to the CRS coordinates the
// heightmap's georeference gives them (read back with GDAL), for a projected and a geographic CRS
// and for a heightmap rotated into a +Y-up scene; the pixels are the render's; and every view that
// is not an orthographic top-down, north-up view of one georeferenced heightmap is refused with
// exit 2 and no output.
#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <ogr_spatialref.h>

#include <cmath>

#include "heightmap/nyh.h"
#include "nytr_test.h"

using namespace nytr;
using namespace nytr::test;

namespace {

std::string wkt_of(const char* user_input) {
  OGRSpatialReference srs;
  EXPECT_EQ(srs.SetFromUserInput(user_input), OGRERR_NONE) << user_input;
  char* wkt = nullptr;
  const char* opts[] = {"FORMAT=WKT2_2018", nullptr};
  srs.exportToWkt(&wkt, opts);
  std::string s = wkt;
  CPLFree(wkt);
  return s;
}

// A 17 x 13 grid of gentle hills with the given georeference.
void write_dem(const std::string& path, const heightmap::Georeference& geo) {
  heightmap::HeightmapData d;
  d.width = 17;
  d.height = 13;
  for (uint32_t y = 0; y < d.height; ++y)
    for (uint32_t x = 0; x < d.width; ++x) d.heights.push_back(float(3.0 * std::sin(0.4 * x) * std::cos(0.3 * y)));
  d.geo = geo;
  d.source_path = "synthetic";
  heightmap::write_heightmap(path, d);
}

std::string scene(const std::string& camera, const std::string& transform = "[]",
                  const std::string& extra_objects = "") {
  return R"({
    "camera": )" +
         camera + R"(,
    "film": {"width": 32, "height": 24, "spp": 4},
    "lights": [{"type": "sky", "up": [0, 0, 1], "scale": 0.02, "sun": {"azimuth": 315, "elevation": 40}}],
    "objects": [{"geometry": "dem.nyh", "transform": )" +
         transform + "}" + extra_objects + R"(]
  })";
}

struct Corners {
  double gt[6];
  std::string wkt;
};

Corners read_back(const std::string& path) {
  static bool once = (GDALAllRegister(), true);
  (void)once;
  Corners c{};
  std::unique_ptr<GDALDataset> ds(GDALDataset::Open(path.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY));
  EXPECT_TRUE(ds) << path;
  if (!ds) return c;
  EXPECT_EQ(ds->GetGeoTransform(c.gt), CE_None);
  EXPECT_EQ(ds->GetRasterXSize(), 32);
  EXPECT_EQ(ds->GetRasterYSize(), 24);
  EXPECT_EQ(ds->GetRasterCount(), 4);
  if (const OGRSpatialReference* srs = ds->GetSpatialRef()) {
    char* wkt = nullptr;
    const char* opts[] = {"FORMAT=WKT2_2018", nullptr};
    srs->exportToWkt(&wkt, opts);
    c.wkt = wkt;
    CPLFree(wkt);
  }
  return c;
}

bool same_crs(const std::string& a, const std::string& b) {
  OGRSpatialReference x, y;
  return x.importFromWkt(a.c_str()) == OGRERR_NONE && y.importFromWkt(b.c_str()) == OGRERR_NONE && x.IsSame(&y);
}

// The CRS coordinates of a pixel corner (col, row) through a geotransform.
std::pair<double, double> apply(const double* gt, double col, double row) {
  return {gt[0] + col * gt[1] + row * gt[2], gt[3] + col * gt[4] + row * gt[5]};
}

}  // namespace

TEST(GeoTiff, ProjectedCrsCornersAndPixels) {
  ScratchDir dir;
  heightmap::Georeference g;
  g.origin_x = 500015.0;  // the south-west sample's centre (pixel-is-area: the raster's corner is 15 m further out)
  g.origin_y = 4000015.0;
  g.step_x = g.step_y = 30.0;
  g.spacing_x_m = g.spacing_y_m = 30.0;
  g.crs_wkt = wkt_of("EPSG:32632");
  write_dem(dir / "dem.nyh", g);
  // View centred on local (400, 170) m, 240 m tall: 10 m pixels, 320 x 240 m.
  write_text(dir / "s.json", scene(R"({"type": "orthographic", "position": [400, 170, 100], "look_at": [400, 170, 0],
                                       "up": [0, 1, 0], "height": 240})"));
  ToolRun r = render({dir / "s.json", "-o", dir / "map.exr", "--geotiff", dir / "map.tif", "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  Corners c = read_back(dir / "map.tif");
  // Top-left corner of pixel (0, 0): local (400 - 160, 170 + 120) = (240, 290) m -> CRS origin + local.
  auto [x0, y0] = apply(c.gt, 0, 0);
  EXPECT_NEAR(x0, 500015.0 + 240.0, 1e-6);
  EXPECT_NEAR(y0, 4000015.0 + 290.0, 1e-6);
  auto [x1, y1] = apply(c.gt, 32, 24);  // bottom-right corner of the last pixel
  EXPECT_NEAR(x1, 500015.0 + 560.0, 1e-6);
  EXPECT_NEAR(y1, 4000015.0 + 50.0, 1e-6);
  EXPECT_EQ(c.gt[2], 0.0);
  EXPECT_EQ(c.gt[4], 0.0);
  EXPECT_TRUE(same_crs(c.wkt, g.crs_wkt)) << c.wkt;
  // The pixels are the render's beauty in sRGB with its coverage as alpha.
  film::ExrImage exr = film::read_exr(dir / "map.exr");
  std::unique_ptr<GDALDataset> ds(GDALDataset::Open((dir / "map.tif").c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY));
  ASSERT_TRUE(ds);
  std::vector<uint8_t> red(32 * 24), alpha(32 * 24);
  ASSERT_EQ(ds->GetRasterBand(1)->RasterIO(GF_Read, 0, 0, 32, 24, red.data(), 32, 24, GDT_Byte, 0, 0), CE_None);
  ASSERT_EQ(ds->GetRasterBand(4)->RasterIO(GF_Read, 0, 0, 32, 24, alpha.data(), 32, 24, GDT_Byte, 0, 0), CE_None);
  EXPECT_EQ(ds->GetRasterBand(4)->GetColorInterpretation(), GCI_AlphaBand);
  for (size_t i = 0; i < red.size(); ++i) {
    float v = std::clamp(channel(exr, "R")[i], 0.f, 1.f);
    float s = v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.f / 2.4f) - 0.055f;
    EXPECT_EQ(int(red[i]), int(std::lround(s * 255.f))) << i;
    EXPECT_EQ(int(alpha[i]), int(std::lround(channel(exr, "A")[i] * 255.f))) << i;
  }
  // The view reaches past the grid's east edge (local x 480 m): the last column is transparent.
  EXPECT_EQ(alpha[0], 255);
  EXPECT_EQ(alpha[31], 0);
}

TEST(GeoTiff, GeographicCrsAndARotatedHeightmap) {
  ScratchDir dir;
  heightmap::Georeference g;
  g.geographic = true;
  g.origin_x = 7.5;
  g.origin_y = 46.25;
  g.step_x = g.step_y = 1.0 / 1200.0;  // 3 arc seconds
  g.spacing_x_m = 63.9;                // what nytr-heightmap would compute near 46.25° N
  g.spacing_y_m = 92.6;
  g.crs_wkt = wkt_of("EPSG:4326");
  write_dem(dir / "dem.nyh", g);
  // The heightmap turned into a +Y-up scene (north = -Z): the camera looks down -Y with up -Z.
  // Centre: local (500, 600) m -> scene (500, 0, -600); 480 m tall, 20 m pixels.
  write_text(
      dir / "s.json",
      scene(
          R"({"type": "orthographic", "position": [500, 100, -600], "look_at": [500, 0, -600], "up": [0, 0, -1], "height": 480})",
          R"([{"rotate": {"axis": [1, 0, 0], "angle": -90}}])"));
  ToolRun r = render({dir / "s.json", "-o", dir / "map.exr", "--geotiff", dir / "map.tif", "-q"});
  ASSERT_EQ(r.code, 0) << r.err;
  Corners c = read_back(dir / "map.tif");
  // Pixel (0, 0)'s top-left corner: local (500 - 320, 600 + 240) m -> degrees through the spacing.
  auto [x0, y0] = apply(c.gt, 0, 0);
  EXPECT_NEAR(x0, 7.5 + 180.0 / 63.9 / 1200.0, 1e-9);
  EXPECT_NEAR(y0, 46.25 + 840.0 / 92.6 / 1200.0, 1e-9);
  auto [x1, y1] = apply(c.gt, 32, 24);
  EXPECT_NEAR(x1, 7.5 + 820.0 / 63.9 / 1200.0, 1e-9);
  EXPECT_NEAR(y1, 46.25 + 360.0 / 92.6 / 1200.0, 1e-9);
  EXPECT_TRUE(same_crs(c.wkt, g.crs_wkt));
}

TEST(GeoTiff, RefusesViewsThatAreNotGeoreferencedMaps) {
  ScratchDir dir;
  heightmap::Georeference g;
  g.crs_wkt = wkt_of("EPSG:32632");
  write_dem(dir / "dem.nyh", g);
  heightmap::Georeference plain;  // no CRS
  write_dem(dir / "plain.nyh", plain);
  const std::string down =
      R"({"type": "orthographic", "position": [8, 6, 50], "look_at": [8, 6, 0], "up": [0, 1, 0], "height": 10})";
  struct Case {
    std::string name, scene, message;
  } cases[] = {
      {"perspective", scene(R"({"position": [8, 6, 50], "look_at": [8, 6, 0], "up": [0, 1, 0]})"), "orthographic"},
      {"tilted",
       scene(
           R"({"type": "orthographic", "position": [8, 0, 50], "look_at": [8, 6, 0], "up": [0, 1, 0], "height": 10})"),
       "straight down"},
      {"east up",
       scene(
           R"({"type": "orthographic", "position": [8, 6, 50], "look_at": [8, 6, 0], "up": [1, 0, 0], "height": 10})"),
       "north up"},
      {"rotated heightmap", scene(down, R"([{"rotate": {"axis": [0, 0, 1], "angle": 10}}])"), "north up"},
      {"two heightmaps", scene(down, "[]", R"(, {"geometry": "dem.nyh", "transform": [{"translate": [100, 0, 0]}]})"),
       "exactly one heightmap"},
      {"no CRS", std::string(scene(down)).replace(scene(down).find("dem.nyh"), 7, "plain.nyh"), "has no CRS"},
  };
  for (const Case& k : cases) {
    write_text(dir / "s.json", k.scene);
    ToolRun r = render({dir / "s.json", "-o", dir / "map.exr", "--geotiff", dir / "map.tif"});
    EXPECT_EQ(r.code, 2) << k.name << ": " << r.err;
    EXPECT_NE(r.err.find("nytr-render: error: --geotiff"), std::string::npos) << k.name << ": " << r.err;
    EXPECT_NE(r.err.find(k.message), std::string::npos) << k.name << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir / "map.exr")) << k.name;
    EXPECT_FALSE(fs::exists(dir / "map.png")) << k.name;
    EXPECT_FALSE(fs::exists(dir / "map.tif")) << k.name;
  }
  write_text(dir / "s.json", scene(down));
  ToolRun r = render({dir / "s.json", "-o", dir / "map.exr", "--geotiff", dir / "map.png"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--geotiff must name a .tif file"), std::string::npos) << r.err;
  // The directory holds only what the test wrote.
  size_t n = 0;
  for (auto& e : fs::directory_iterator(dir.path()))
    n += e.path().filename() != "s.json" && e.path().extension() != ".nyh";
  EXPECT_EQ(n, 0u);
}
