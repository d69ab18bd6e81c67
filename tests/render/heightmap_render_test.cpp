// A DEM rendered through the heightmap intersector (.nyh) equals the same DEM triangulated with
// the same cell split and rendered as a mesh (.nyg): same samples, same image within float noise.
#include <gtest/gtest.h>

#include <cmath>

#include "heightmap/nyh.h"
#include "intersect/heightmap.h"
#include "nytr_test.h"

using namespace nytr;
using namespace nytr::test;

namespace {

std::string scene_json(const std::string& geometry) {
  return R"({
    "camera": {"position": [32, -22, 42], "look_at": [32, 30, 0], "up": [0, 0, 1], "fov": 50},
    "film": {"width": 48, "height": 40, "spp": 16},
    "lights": [{"type": "directional", "direction": [1, 0.5, -1], "irradiance": 3},
               {"type": "environment", "radiance": 0.2}],
    "objects": [{"geometry": ")" +
         geometry + R"(", "material": "ground", "smooth_normals": false}],
    "materials": {"ground": {"nodes": {"g": {"type": "lambert", "color": [0.6, 0.5, 0.4]}}, "output": "g"}}
  })";
}

}  // namespace

TEST(HeightmapRender, EqualsTheTriangulatedMesh) {
  ScratchDir dir;
  if (std::getenv("NYTR_KEEP")) std::printf("scratch: %s\n", dir.path().c_str());
  // A 33 x 33 grid of hills with a no-data hole.
  heightmap::HeightmapData data;
  data.width = data.height = 33;
  data.geo.spacing_x_m = data.geo.spacing_y_m = 2.0;
  data.heights.resize(33 * 33);
  std::vector<bool> hole(33 * 33, false);
  for (uint32_t y = 0; y < 33; ++y)
    for (uint32_t x = 0; x < 33; ++x) {
      data.heights[y * 33 + x] = float(6.0 * std::sin(x * 0.3) * std::cos(y * 0.25) + 0.1 * x);
      hole[y * 33 + x] = (x >= 14 && x <= 17 && y >= 10 && y <= 12);
    }
  data.nodata.assign(heightmap::mask_bytes(33 * 33), 0);
  for (size_t i = 0; i < hole.size(); ++i)
    if (hole[i]) data.nodata[i / 8] |= uint8_t(1u << (i % 8));
  data.source_path = "synthetic";
  data.source_hash = "0000000000000000";
  std::string nyh = (dir / "dem.nyh");
  heightmap::write_heightmap(nyh, data);

  // The same triangles as a mesh.
  heightmap::HeightmapFile file = heightmap::HeightmapFile::open(nyh);
  intersect::HeightField hf = intersect::HeightField::from_file(file, false);
  geometry::MeshData mesh;
  // Primitive ids are 2 (y W + x) + triangle, W the grid width in samples (intersect/heightmap.h).
  for (uint32_t cell_y = 0; cell_y + 1 < hf.height; ++cell_y)
    for (uint32_t cell_x = 0; cell_x + 1 < hf.width; ++cell_x)
      for (uint32_t tri = 0; tri < 2; ++tri) {
        uint32_t p = 2 * (cell_y * hf.width + cell_x) + tri;
        Vec3 v[3];
        if (!intersect::heightfield_triangle(hf, p, v[0], v[1], v[2])) continue;
        for (const Vec3& q : v) {
          mesh.positions.insert(mesh.positions.end(), {q.x, q.y, q.z});
          mesh.indices.push_back(uint32_t(mesh.indices.size()));
        }
        mesh.triangle_object.push_back(0);
        mesh.triangle_material.push_back(0);
      }
  ASSERT_LT(mesh.triangle_object.size(), size_t(2 * 32 * 32));  // the hole removed triangles
  mesh.object_names = {"dem"};
  mesh.materials = {{"ground", lambert_tree(0.6, 0.5, 0.4)}};
  mesh.source_path = "synthetic";
  mesh.source_hash = "0000000000000000";
  std::string nyg = (dir / "dem.nyg");
  geometry::write_geometry(nyg, mesh);

  write_text((dir / "a.json"), scene_json(nyh));
  write_text((dir / "b.json"), scene_json(nyg));
  ToolRun a = render({(dir / "a.json"), "-o", (dir / "a.exr"), "-q"});
  ToolRun b = render({(dir / "b.json"), "-o", (dir / "b.exr"), "-q"});
  ASSERT_EQ(a.code, 0) << a.err;
  ASSERT_EQ(b.code, 0) << b.err;
  film::ExrImage ia = film::read_exr((dir / "a.exr")), ib = film::read_exr((dir / "b.exr"));
  // Same samples on the same surface: pixels agree except where a ray grazes a cell edge and the
  // two intersectors round differently (then that one path differs). Allow 2% of pixels.
  size_t n = size_t(ia.width) * size_t(ia.height), differ = 0;
  double sum_a = 0, sum_b = 0;
  for (const char* ch : {"R", "G", "B"}) {
    const auto& ca = channel(ia, ch);
    const auto& cb = channel(ib, ch);
    for (size_t i = 0; i < n; ++i) {
      sum_a += ca[i];
      sum_b += cb[i];
      if (std::abs(ca[i] - cb[i]) > 1e-3f * std::max(1.f, std::abs(cb[i]))) ++differ;
    }
  }
  EXPECT_LT(double(differ) / double(3 * n), 0.02) << differ << " of " << 3 * n << " pixel channels differ";
  // The image means agree within the noise of an image mean, measured over seeds of the mesh render.
  std::vector<double> means;
  for (int seed = 1; seed <= 6; ++seed) {
    std::string out = dir / ("s" + std::to_string(seed) + ".exr");
    ToolRun r = render({dir / "b.json", "-o", out, "-q", "--no-preview", "--seed", std::to_string(seed)});
    ASSERT_EQ(r.code, 0) << r.err;
    film::ExrImage im = film::read_exr(out);
    double s = 0;
    for (const char* ch : {"R", "G", "B"})
      for (float v : channel(im, ch)) s += v;
    means.push_back(s);
  }
  double m = 0, v = 0;
  for (double x : means) m += x / double(means.size());
  for (double x : means) v += (x - m) * (x - m) / double(means.size() - 1);
  double sigma = std::sqrt(v);  // of one render's sum; the difference of two renders has sqrt(2) of it
  EXPECT_LT(std::abs(sum_a - sum_b), 4.0 * std::sqrt(2.0) * sigma)
      << "heightmap " << sum_a << " vs mesh " << sum_b << ", one-render sigma " << sigma;
  // And the terrain is really there: hits cover most of the frame, the hole lets the environment through.
  const auto& alpha = channel(ia, "A");
  double covered = 0;
  for (float v : alpha) covered += v;
  EXPECT_GT(covered / double(n), 0.5);
}
