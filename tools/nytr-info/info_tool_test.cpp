// Runs the real nytr-info binary on a file written by write_geometry.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "geometry/nyg.h"
#include "tool_run.h"

namespace fs = std::filesystem;

namespace {

using nytr::test::ToolRun;

ToolRun run(const fs::path&, const std::string& args) {
  return nytr::test::run_command(std::string(NYTR_INFO_EXE) + " " + args, "", 60);
}

fs::path fresh_dir() {
  fs::path d = fs::temp_directory_path() / ("nytr_info_test_" + std::to_string(getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

}  // namespace

TEST(InfoTool, DescribesAGeometryFile) {
  fs::path dir = fresh_dir();
  nytr::geometry::MeshData m;
  m.positions = {0, 0, 0, 1, 0, 0, 0, 2, 0};
  m.normals = {0, 0, 1, 0, 0, 1, 0, 0, 1};
  m.indices = {0, 1, 2};
  m.triangle_object = {0};
  m.triangle_material = {0};
  m.object_names = {"wedge"};
  m.materials = {{"clay", R"({"nodes":{"b":{"type":"lambert","color":0.5}},"output":"b"})"}};
  m.source_path = "/src/wedge.obj";
  m.source_hash = "00112233445566ff";
  m.settings_json = R"({"crease_angle_deg":30})";
  nytr::geometry::write_geometry((dir / "w.nyg").string(), m);
  ToolRun r = run(dir, (dir / "w.nyg").string() + " --sections");
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  for (const char* expected :
       {"nytr geometry (.nyg) version 1", "vertices:  3", "triangles: 1", "normals:   yes", "uvs:       no",
        "bounds:    (0, 0, 0) - (1, 2, 0)", "0 wedge (1 triangles)", "0 clay (1 triangles): {\"nodes\"",
        "source:    /src/wedge.obj", "00112233445566ff", "crease_angle_deg", "made by:   nytr", "positions (id 1)"})
    EXPECT_NE(r.out.find(expected), std::string::npos) << "missing '" << expected << "' in:\n" << r.out;
}

TEST(InfoTool, BadAndUnsupportedFilesExitWith3) {
  fs::path dir = fresh_dir();
  std::ofstream(dir / "x.abc") << "what";
  ToolRun r = run(dir, (dir / "x.abc").string());
  EXPECT_EQ(r.code, 3);
  EXPECT_EQ(r.out, "");
  EXPECT_NE(r.err.find("x.abc: unsupported file type '.abc'"), std::string::npos) << r.err;
  std::ofstream(dir / "x.exr") << "not an image";
  r = run(dir, (dir / "x.exr").string());
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("x.exr"), std::string::npos) << r.err;
  std::ofstream(dir / "bad.nyg") << "garbage";
  r = run(dir, (dir / "bad.nyg").string());
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("bad.nyg:byte 0"), std::string::npos) << r.err;
}

TEST(InfoTool, DescribesARenderedImage) {
  // The committed Cornell reference carries the renderer's header.
  std::string ref = std::string(NYTR_SOURCE_DIR) + "/tests/render/ref/cornell-64.exr";
  fs::path dir = fresh_dir();
  ToolRun r = run(dir, ref);
  EXPECT_EQ(r.code, 0) << r.err;
  for (const char* expected :
       {"OpenEXR 64x64, 49 channels", "CryptoObject00: A B G R", "IndexMA: X (uint)", "IndexOB: X (uint)", "depth: Z",
        "nytr/integrator: pt", "nytr/spp: 16384", "cryptomatte/"})
    EXPECT_NE(r.out.find(expected), std::string::npos) << "missing '" << expected << "' in:\n" << r.out;
}

TEST(InfoTool, ReadsOnlyTheHeadersOfAnImage) {
  // The Cornell reference with its pixel data cut short: the headers are whole, the pixels are not
  // there to read. nytr-info describes it all the same (it reads a few kilobytes of a 300 MB frame).
  std::string ref = std::string(NYTR_SOURCE_DIR) + "/tests/render/ref/cornell-64.exr";
  fs::path dir = fresh_dir();
  std::ifstream in(ref, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const fs::path cut = dir / "cut.exr";
  std::ofstream(cut, std::ios::binary) << bytes.substr(0, bytes.size() * 7 / 10);
  ToolRun r = run(dir, cut.string());
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("OpenEXR 64x64, 49 channels"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("nytr/spp: 16384"), std::string::npos) << r.out;
}

#include "heightmap/nyh.h"
#include "info_tool.h"

TEST(InfoTool, DescribesAHeightmap) {
  fs::path dir = fresh_dir();
  nytr::heightmap::HeightmapData d;
  d.width = 5;
  d.height = 4;
  for (int i = 0; i < 20; ++i) d.heights.push_back(100.f + float(i));
  d.nodata.assign(nytr::heightmap::mask_bytes(20), 0);
  nytr::heightmap::set_nodata(d.nodata, 0);  // the lowest and the highest samples are holes
  nytr::heightmap::set_nodata(d.nodata, 19);
  d.geo.spacing_x_m = 63.5;
  d.geo.spacing_y_m = 92.5;
  d.geo.exaggeration = 2;
  d.geo.origin_x = 7.5;
  d.geo.origin_y = 46.25;
  d.geo.step_x = d.geo.step_y = 0.00083333333333333339;
  d.geo.geographic = true;
  d.geo.pixel_is_point = true;
  d.geo.crs_wkt = R"(GEOGCRS["WGS 84",DATUM["World Geodetic System 1984",ELLIPSOID["WGS 84",6378137,298.257223563]]])";
  d.source_path = "/src/N46E007.hgt";
  d.source_hash = "0123456789abcdef";
  d.settings_json = R"({"tool":"nytr-heightmap","nodata":-32768})";
  nytr::heightmap::write_heightmap((dir / "t.nyh").string(), d);
  ToolRun r = run(dir, (dir / "t.nyh").string());
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  for (const char* expected :
       {"nytr heightmap (.nyh) version 1", "size:         5 x 4 samples (4 x 3 cells), tiles of 2^4 cells",
        "spacing:      63.5 m east, 92.5 m north", "extent:       254 m x 277.5 m", "exaggeration: 2",
        "heights:      101 .. 118 m", "no-data:      2 of 20 samples (10 %)",
        "CRS:          WGS 84 (GEOGCRS), geographic", "origin:       (7.5, 46.25) south-west sample",
        "step:         (0.000833333333333, 0.000833333333333) degrees", "north-east:   (7.50333333333, 46.2525)",
        "points (pixel-is-point)", "source:       /src/N46E007.hgt", "0123456789abcdef", "\"nodata\":-32768",
        "made by:      nytr"})
    EXPECT_NE(r.out.find(expected), std::string::npos) << "missing '" << expected << "' in:\n" << r.out;
  EXPECT_EQ(r.out.find("CRS WKT"), std::string::npos);
  r = run(dir, "--sections " + (dir / "t.nyh").string());
  EXPECT_NE(r.out.find("heights (id 1)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("CRS WKT:      GEOGCRS[\"WGS 84\",DATUM"), std::string::npos) << r.out;
  std::ofstream(dir / "bad.nyh") << "garbage";
  r = run(dir, (dir / "bad.nyh").string());
  EXPECT_EQ(r.code, 3);
  EXPECT_NE(r.err.find("bad.nyh:byte 0"), std::string::npos) << r.err;
}

TEST(InfoTool, CrsSummary) {
  EXPECT_EQ(nytr::tools::crs_summary(""), "none");
  EXPECT_EQ(nytr::tools::crs_summary(R"(PROJCRS["WGS 84 / UTM zone 32N",BASEGEOGCRS["WGS 84"]])"),
            "WGS 84 / UTM zone 32N (PROJCRS)");
  EXPECT_EQ(nytr::tools::crs_summary("garbage"), "(unparsed WKT, 7 characters)");
}
