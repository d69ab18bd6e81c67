// Runs the real nytr-heightmap binary on small rasters made here with GDAL (no network): a
// geographic GeoTIFF with a known georeference and no-data, a projected pixel-is-point one, an image,
// an EXR with NaN, scattered points; and bad inputs, each refused with exit 3 and no output left.
#include "heightmap_tool.h"

#include <OpenImageIO/imageio.h>
#include <gdal_priv.h>
#include <gtest/gtest.h>
#include <ogr_spatialref.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <set>
#include <sstream>

#include "heightmap/nyh.h"
#include "tool_run.h"

namespace fs = std::filesystem;
using nytr::heightmap::HeightmapFile;

namespace {

using nytr::test::ToolRun;

std::string slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string fresh_dir(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("nyh_tool_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d.string();
}

// `args` are shell words; the streams are captured outside `dir`, so only the tool writes there.
ToolRun run(const std::string&, const std::string& args) {
  return nytr::test::run_command(std::string(NYTR_HEIGHTMAP_EXE) + " " + args, "", 60);
}

void expect_only(const std::string& dir, std::set<std::string> names) {
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_TRUE(names.count(e.path().filename().string())) << "left behind: " << e.path();
}

// Writes a GeoTIFF: `values` row-major with row 0 the top (north) row, as rasters are.
void write_geotiff(const std::string& path, int w, int h, const std::vector<float>& values, const double gt[6],
                   int epsg, GDALDataType type, std::optional<double> nodata, bool point = false) {
  GDALAllRegister();
  GDALDriver* drv = GetGDALDriverManager()->GetDriverByName("GTiff");
  ASSERT_NE(drv, nullptr);
  GDALDataset* ds = drv->Create(path.c_str(), w, h, 1, type, nullptr);
  ASSERT_NE(ds, nullptr);
  ds->SetGeoTransform(const_cast<double*>(gt));
  OGRSpatialReference srs;
  srs.importFromEPSG(epsg);
  ds->SetSpatialRef(&srs);
  if (point) ds->SetMetadataItem("AREA_OR_POINT", "Point");
  GDALRasterBand* b = ds->GetRasterBand(1);
  if (nodata) b->SetNoDataValue(*nodata);
  ASSERT_EQ(b->RasterIO(GF_Write, 0, 0, w, h, const_cast<float*>(values.data()), w, h, GDT_Float32, 0, 0), CE_None);
  GDALClose(ds);
}

}  // namespace

TEST(HeightmapTool, GeographicGeoTiffSpacingAndNodata) {
  // A 3-arc-second tile at 60 N (SRTM-like, Int16 with -32768 no-data).
  std::string dir = fresh_dir("geo");
  const int w = 24, h = 16;
  const double step = 1.0 / 1200, lon0 = 10.0, lat_top = 60.0 + h * step / 2;
  const double gt[6] = {lon0, step, 0, lat_top, 0, -step};
  std::vector<float> v(w * h);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) v[r * w + c] = float(100 + 2 * c + 10 * r);
  v[0] = -32768;          // north-west corner
  v[5 * w + 7] = -32768;  // raster row 5, column 7
  write_geotiff(dir + "/dem.tif", w, h, v, gt, 4326, GDT_Int16, -32768.0);
  ToolRun r = run(dir, dir + "/dem.tif -o " + dir + "/dem.nyh --exaggeration 1.5 -q");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(r.out, "");
  HeightmapFile f = HeightmapFile::open(dir + "/dem.nyh");
  ASSERT_EQ(f.width(), uint32_t(w));
  ASSERT_EQ(f.height(), uint32_t(h));
  // Rows are stored south first: raster row r is stored row h-1-r.
  EXPECT_TRUE(f.is_nodata(uint64_t(h - 1) * w + 0));
  EXPECT_TRUE(f.is_nodata(uint64_t(h - 1 - 5) * w + 7));
  EXPECT_EQ(f.valid_count(), uint64_t(w * h - 2));
  EXPECT_EQ(f.heights()[0 * w + 3], v[(h - 1) * w + 3]);
  EXPECT_EQ(f.height_min(), 100 + 2 * 1.f);  // the top row's first valid value
  const auto& g = f.georeference();
  EXPECT_TRUE(g.geographic);
  EXPECT_FALSE(g.pixel_is_point);
  EXPECT_EQ(g.exaggeration, 1.5);
  EXPECT_NEAR(g.origin_x, lon0 + step / 2, 1e-12);
  EXPECT_NEAR(g.origin_y, lat_top - (h - 0.5) * step, 1e-12);
  EXPECT_NEAR(g.step_x, step, 1e-15);
  // WGS 84 at 60 N: 1 degree of latitude is 111412.9 m, of longitude 55799.97 m (Snyder 1987,
  // table of lengths of a degree); east-west spacing about half the north-south one.
  const double lat = 60.0 * M_PI / 180;
  EXPECT_NEAR(g.spacing_y_m, step * 111412.9, 0.01);
  EXPECT_NEAR(g.spacing_x_m, step * 55800.0, 0.01);
  EXPECT_NEAR(g.spacing_x_m / g.spacing_y_m, std::cos(lat), 0.003);
  EXPECT_NE(g.crs_wkt.find("WGS 84"), std::string::npos);
  EXPECT_EQ(f.source_path(), dir + "/dem.tif");
  EXPECT_EQ(f.source_hash().size(), 16u);
  EXPECT_NE(f.settings_json().find("gdal:GTiff"), std::string::npos);
  // The library's own ellipsoid formula at the equator and the pole.
  auto eq = nytr::tools::metres_per_radian(0, 6378137, 298.257223563);
  EXPECT_NEAR(eq.east, 6378137, 1e-6);
  EXPECT_NEAR(nytr::tools::metres_per_radian(M_PI / 2, 6378137, 298.257223563).east, 0, 1e-6);

  // --nodata overrides the file's value; the old no-data value becomes a (very low) height.
  r = run(dir, dir + "/dem.tif -o " + dir + "/dem2.nyh --nodata 110 -q");
  ASSERT_EQ(r.code, 0) << r.err;
  HeightmapFile f2 = HeightmapFile::open(dir + "/dem2.nyh");
  EXPECT_EQ(f2.valid_count(), uint64_t(w * h - 2));  // raster (column 5, row 0) and (0, 1) hold 110
  EXPECT_EQ(f2.height_min(), -32768.f);
  expect_only(dir, {"dem.tif", "dem.nyh", "dem2.nyh"});
}

TEST(HeightmapTool, ProjectedPixelIsPointAndFloat) {
  std::string dir = fresh_dir("utm");
  const int w = 9, h = 7;
  const double gt[6] = {500000, 30, 0, 4000000, 0, -30};
  std::vector<float> v(w * h);
  for (int i = 0; i < w * h; ++i) v[i] = 0.5f * float(i);
  v[10] = NAN;
  write_geotiff(dir + "/utm.tif", w, h, v, gt, 32633, GDT_Float32, std::nullopt, true);
  ToolRun r = run(dir, dir + "/utm.tif -o " + dir + "/utm.nyh");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err.find("warning"), std::string::npos) << r.err;
  HeightmapFile f = HeightmapFile::open(dir + "/utm.nyh");
  EXPECT_TRUE(f.georeference().pixel_is_point);
  EXPECT_FALSE(f.georeference().geographic);
  EXPECT_EQ(f.georeference().spacing_x_m, 30);
  EXPECT_EQ(f.georeference().spacing_y_m, 30);
  EXPECT_EQ(f.valid_count(), uint64_t(w * h - 1));
  EXPECT_TRUE(f.is_nodata(uint64_t(h - 1 - 1) * w + 1));
  // Sample (0, 0) is the south-west sample; its CRS position is the same point GDAL reports.
  EXPECT_NEAR(f.georeference().origin_y, 4000000 - (h - 0.5) * 30, 1e-6);
}

TEST(HeightmapTool, ImagesThroughOpenImageIO) {
  std::string dir = fresh_dir("img");
  const int w = 5, h = 4;
  std::vector<float> px(w * h);
  for (int i = 0; i < w * h; ++i) px[i] = float(i) / 19.f;
  px[2] = NAN;
  {
    auto out = OIIO::ImageOutput::create(dir + "/sim.exr");
    ASSERT_TRUE(out);
    OIIO::ImageSpec spec(w, h, 1, OIIO::TypeDesc::FLOAT);
    ASSERT_TRUE(out->open(dir + "/sim.exr", spec));
    ASSERT_TRUE(out->write_image(OIIO::TypeDesc::FLOAT, px.data()));
    out->close();
  }
  ToolRun r = run(dir, dir + "/sim.exr -o " + dir + "/sim.nyh --scale 2.5 -q");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  HeightmapFile f = HeightmapFile::open(dir + "/sim.nyh");
  EXPECT_EQ(f.georeference().spacing_x_m, 2.5);
  EXPECT_EQ(f.valid_count(), uint64_t(w * h - 1));
  EXPECT_TRUE(f.is_nodata(uint64_t(h - 1) * w + 2));  // image row 0 is the north row
  EXPECT_EQ(f.heights()[1], px[(h - 1) * w + 1]);
  EXPECT_NE(f.settings_json().find("oiio:openexr"), std::string::npos) << f.settings_json();
}

TEST(HeightmapTool, ScatteredPointsDelaunay) {
  std::string dir = fresh_dir("pts");
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0, 100);
  std::ofstream pts(dir + "/cloud.xyz");
  pts << "# x y z\n0 0 5\n100 0 205\n0 100 305\n100 100 505\n";
  for (int i = 0; i < 500; ++i) {
    double x = u(rng), y = u(rng);
    pts << x << "," << y << "," << 5 + 2 * x + 3 * y << "\n";
  }
  pts.close();
  ToolRun r = run(dir, "--points " + dir + "/cloud.xyz --spacing 5 -o " + dir + "/pts.nyh -q");
  ASSERT_EQ(r.code, 0) << r.err;
  HeightmapFile f = HeightmapFile::open(dir + "/pts.nyh");
  ASSERT_EQ(f.width(), 21u);
  ASSERT_EQ(f.height(), 21u);
  EXPECT_EQ(f.valid_count(), 21u * 21u);
  for (uint32_t y = 0; y < 21; ++y)
    for (uint32_t x = 0; x < 21; ++x)  // a plane is reproduced exactly by linear interpolation
      EXPECT_NEAR(f.heights()[y * 21 + x], 5 + 2 * 5.0 * x + 3 * 5.0 * y, 1e-3);
  // A triangle of points: samples outside its hull are no-data.
  std::ofstream tri(dir + "/tri.xyz");
  tri << "0 0 1\n10 0 1\n0 10 1\n";
  tri.close();
  r = run(dir, "--points " + dir + "/tri.xyz --spacing 1 -o " + dir + "/tri.nyh -q");
  ASSERT_EQ(r.code, 0) << r.err;
  HeightmapFile t = HeightmapFile::open(dir + "/tri.nyh");
  EXPECT_FALSE(t.is_nodata(0));
  EXPECT_TRUE(t.is_nodata(10 * 11 + 10));
  EXPECT_EQ(t.valid_count(), 66u);  // x + y <= 10
}

TEST(HeightmapTool, BadInputIsRefusedWithExitCode3AndNoOutput) {
  std::string dir = fresh_dir("bad");
  // Corrupt raster: a TIFF header followed by garbage; and a truncated real GeoTIFF.
  {
    std::ofstream f(dir + "/garbage.tif", std::ios::binary);
    f << "II*\0" << std::string(200, '\x7f');
  }
  const double gt[6] = {0, 10, 0, 100, 0, -10};
  std::vector<float> v(64 * 64, 7.f);
  write_geotiff(dir + "/full.tif", 64, 64, v, gt, 32633, GDT_Float32, std::nullopt);
  {
    std::string bytes = slurp(dir + "/full.tif");
    std::ofstream f(dir + "/truncated.tif", std::ios::binary);
    f << bytes.substr(0, bytes.size() / 2);
  }
  std::vector<float> all(8 * 8, -9999.f);
  write_geotiff(dir + "/allnodata.tif", 8, 8, all, gt, 32633, GDT_Float32, -9999.0);
  auto vrt = [&](const std::string& name, int w, int h, const std::string& geotransform) {
    std::ofstream f(dir + "/" + name);
    f << "<VRTDataset rasterXSize=\"" << w << "\" rasterYSize=\"" << h << "\"><GeoTransform>" << geotransform
      << "</GeoTransform><VRTRasterBand dataType=\"Float32\" band=\"1\"><SimpleSource><SourceFilename "
         "relativeToVRT=\"1\">"
         "full.tif</SourceFilename><SourceBand>1</SourceBand></SimpleSource></VRTRasterBand></VRTDataset>";
  };
  vrt("zero.vrt", 64, 64, "0, 0, 0, 100, 0, -10");
  vrt("negative.vrt", 64, 64, "0, -10, 0, 100, 0, -10");
  vrt("rotated.vrt", 64, 64, "0, 10, 1, 100, 0, -10");
  vrt("absurd.vrt", 2000000, 2000000, "0, 10, 0, 100, 0, -10");
  vrt("tiny.vrt", 1, 64, "0, 10, 0, 100, 0, -10");
  {
    std::ofstream f(dir + "/bad.xyz");
    f << "1 2 3\n4 5 oops\n";
  }
  {
    std::ofstream f(dir + "/line.xyz");
    f << "0 0 0\n1 1 1\n2 2 2\n3 3 3\n";
  }
  struct Case {
    std::string args, expected;
  };
  const std::vector<Case> cases = {
      {"garbage.tif", "garbage.tif"},
      {"truncated.tif", "truncated.tif"},
      {"allnodata.tif", "every sample is no-data"},
      {"zero.vrt", "pixel width 0"},
      {"negative.vrt", "is not positive"},
      {"rotated.vrt", "rotated"},
      {"absurd.vrt", "larger than a .nyh holds"},
      {"tiny.vrt", "at least 2 x 2"},
      {"missing.tif", "missing.tif"},
      {"--points " + dir + "/bad.xyz --spacing 1", "bad.xyz:line 2"},
      {"--points " + dir + "/line.xyz --spacing 0.1", "collinear"},
      {"--points " + dir + "/line.xyz --spacing 1e-9", "larger than a .nyh holds"},
  };
  for (const Case& c : cases) {
    std::string args = c.args.rfind("--", 0) == 0 ? c.args : dir + "/" + c.args;
    ToolRun r = run(dir, args + " -o " + dir + "/out.nyh");
    EXPECT_EQ(r.code, 3) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find("nytr-heightmap: error:"), std::string::npos) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << c.args << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir + "/out.nyh")) << c.args;
  }
  // Bad option values are usage errors (exit 2).
  for (const std::string& args :
       {"--points " + dir + "/line.xyz --spacing 0", "--points " + dir + "/line.xyz --spacing -1",
        dir + "/full.tif --exaggeration 0", dir + "/full.tif --scale -2", std::string("")}) {
    ToolRun r = run(dir, args + " -o " + dir + "/out.nyh");
    EXPECT_EQ(r.code, 2) << args << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir + "/out.nyh"));
  }
  expect_only(dir, {"garbage.tif", "full.tif", "truncated.tif", "allnodata.tif", "zero.vrt", "negative.vrt",
                    "rotated.vrt", "absurd.vrt", "tiny.vrt", "bad.xyz", "line.xyz"});
}

TEST(HeightmapTool, PointsWithACrs) {
  std::string dir = fresh_dir("pts_crs");
  std::ofstream(dir + "/p.xyz") << "500000 4000000 10\n500100 4000000 20\n500000 4000100 30\n500100 4000100 40\n";
  ToolRun r = run(dir, "--points " + dir + "/p.xyz --spacing 10 --crs EPSG:32633 -o " + dir + "/p.nyh -q");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  HeightmapFile f = HeightmapFile::open(dir + "/p.nyh");
  OGRSpatialReference stored, expected;
  ASSERT_EQ(stored.importFromWkt(f.georeference().crs_wkt.c_str()), OGRERR_NONE) << f.georeference().crs_wkt;
  expected.importFromEPSG(32633);
  EXPECT_TRUE(stored.IsSame(&expected));
  EXPECT_EQ(f.georeference().crs_wkt.rfind("PROJCRS[\"WGS 84 / UTM zone 33N\"", 0), 0u);
  EXPECT_FALSE(f.georeference().geographic);
  EXPECT_DOUBLE_EQ(f.georeference().origin_x, 500000.0);
  EXPECT_DOUBLE_EQ(f.georeference().origin_y, 4000000.0);
  EXPECT_NE(f.settings_json().find("\"crs\":\"EPSG:32633\""), std::string::npos) << f.settings_json();
  // A PROJ string is accepted too; without --crs the file has none.
  r = run(dir, "--points " + dir + "/p.xyz --spacing 10 --crs '+proj=utm +zone=33 +datum=WGS84 +units=m' -o " + dir +
                   "/q.nyh -q");
  ASSERT_EQ(r.code, 0) << r.err;
  OGRSpatialReference q;
  ASSERT_EQ(q.importFromWkt(HeightmapFile::open(dir + "/q.nyh").georeference().crs_wkt.c_str()), OGRERR_NONE);
  EXPECT_TRUE(q.IsSame(&expected));
  r = run(dir, "--points " + dir + "/p.xyz --spacing 10 -o " + dir + "/n.nyh -q");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(HeightmapFile::open(dir + "/n.nyh").georeference().crs_wkt, "");
  // Refused as usage errors, nothing written: unreadable, geographic, not in metres, with a raster.
  struct Case {
    std::string args, expected;
  } cases[] = {
      {"--crs EPSG:999999", "--crs: cannot read 'EPSG:999999' as a CRS"},
      {"--crs nonsense", "cannot read 'nonsense'"},
      {"--crs EPSG:4326", "is geographic"},
      {"--crs EPSG:2263", "not the metre"},  // NAD83 / New York Long Island (ftUS)
  };
  for (const Case& c : cases) {
    r = run(dir, "--points " + dir + "/p.xyz --spacing 10 " + c.args + " -o " + dir + "/bad.nyh");
    EXPECT_EQ(r.code, 2) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << c.args << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir + "/bad.nyh")) << c.args;
  }
  double gt[6] = {0, 1, 0, 2, 0, -1};
  write_geotiff(dir + "/r.tif", 2, 2, {1, 2, 3, 4}, gt, 32633, GDT_Float32, std::nullopt);
  r = run(dir, dir + "/r.tif --crs EPSG:32633 -o " + dir + "/bad.nyh");
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("--crs is for --points"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir + "/bad.nyh"));
}
