// nytr-photons and nytr-irradiance as library calls: the files they write (the same bytes for any
// thread count), and their refusals (exit codes through the error types).
#include "photons_tool.h"

#include <gtest/gtest.h>

#include <cstring>

#include "core/error.h"
#include "core/file.h"
#include "film/film.h"
#include "integrators/integrator.h"
#include "integrators/splat.h"
#include "irradiance/nyi.h"
#include "irradiance_tool.h"
#include "nytr_test.h"
#include "photons/nyp.h"
#include "scene/scene.h"
#include "world/world.h"

namespace nytr::tools {
namespace {

std::string write_scene(const test::ScratchDir& dir, const std::string& lights) {
  geometry::write_geometry(dir / "plane.nyg", test::plane_y(-1, 1, -1, 1, 0, test::lambert_tree(0.5, 0.5, 0.5)));
  geometry::write_geometry(dir / "wall.nyg", test::plane_y(0, 1, -1, 1, 0, test::lambert_tree(0.7, 0.2, 0.2)));
  test::write_text(dir / "scene.json", R"({
    "camera": {"position": [-1, 2, 0], "look_at": [0.3, 0, 0], "fov": 60},
    "film": {"width": 16, "height": 16},
    "lights": [)" + lights + R"(],
    "objects": [{"geometry": "plane.nyg"},
                {"geometry": "wall.nyg", "transform": [{"rotate": {"axis": [0, 0, 1], "angle": 90}}, {"translate": [1, 0, 0]}]}]
  })");
  return dir / "scene.json";
}
const char* kLight = R"({"type": "point", "position": [0, 1, 0], "intensity": [5, 5, 5]})";

}  // namespace

TEST(PhotonsTool, WritesTheSameMapForAnyThreadCount) {
  test::ScratchDir dir;
  PhotonsCommand c;
  c.input = write_scene(dir, kLight);
  c.photons = 3000;
  c.caustic_photons = 0;
  c.output = dir / "one.nyp";
  c.threads = 1;
  EXPECT_EQ(run_photons(c), 0);
  c.output = dir / "two.nyp";
  c.threads = 2;
  EXPECT_EQ(run_photons(c), 0);
  EXPECT_EQ(read_file_bytes(dir / "one.nyp"), read_file_bytes(dir / "two.nyp"));
  photons::PhotonMapFile f = photons::PhotonMapFile::open(dir / "one.nyp");
  EXPECT_GE(f.global().size(), 3000u);
  EXPECT_EQ(f.caustic().size(), 0u);
  EXPECT_EQ(f.info().settings["global_photons"], 3000);
}

TEST(PhotonsTool, Refusals) {
  test::ScratchDir dir;
  PhotonsCommand c;
  c.input = write_scene(dir, kLight);
  c.output = dir / "x.exr";
  EXPECT_THROW(run_photons(c), UsageError);
  c.output = dir / "missing-dir/x.nyp";
  EXPECT_THROW(run_photons(c), OutputError);
  c.input = write_scene(dir, R"({"type": "point", "position": [0, 1, 0]})");
  c.output = dir / "x.nyp";
  EXPECT_THROW(run_photons(c), InputError);  // a light without its intensity
  EXPECT_FALSE(std::filesystem::exists(dir / "x.nyp"));
}

TEST(PhotonsTool, ASceneWithoutLightIsShotUnderTheDefaultLighting) {
  // As nytr-render lights it (scene::add_default_lighting), so the map matches the image it serves.
  test::ScratchDir dir;
  PhotonsCommand c;
  c.input = write_scene(dir, "");
  c.output = dir / "x.nyp";
  c.photons = 2000;
  c.caustic_photons = 0;
  EXPECT_EQ(run_photons(c), 0);
  EXPECT_GE(photons::PhotonMapFile::open(dir / "x.nyp").global().size(), 1000u);
}

TEST(IrradianceTool, WritesTheSameCacheForAnyThreadCount) {
  test::ScratchDir dir;
  IrradianceCommand c;
  c.input = write_scene(dir, kLight);
  c.theta_samples = 4;
  c.accuracy = 0.5f;
  c.output = dir / "one.nyi";
  c.threads = 1;
  EXPECT_EQ(run_irradiance(c), 0);
  c.output = dir / "two.nyi";
  c.threads = 2;
  EXPECT_EQ(run_irradiance(c), 0);
  EXPECT_EQ(read_file_bytes(dir / "one.nyi"), read_file_bytes(dir / "two.nyi"));
  irradiance::CacheFile f = irradiance::CacheFile::open(dir / "one.nyi");
  EXPECT_GT(f.size(), 0u);
  EXPECT_EQ(f.info().settings["theta_samples"], 4);
  EXPECT_EQ(f.info().settings["width"], 16);
}

TEST(IrradianceTool, Refusals) {
  test::ScratchDir dir;
  IrradianceCommand c;
  c.input = write_scene(dir, kLight);
  c.output = dir / "x.nyp";
  EXPECT_THROW(run_irradiance(c), UsageError);
  c.output = dir / "x.nyi";
  c.sets = {"integrator.indirect.accuracy=-1"};
  EXPECT_THROW(run_irradiance(c), InputError);
}

}  // namespace nytr::tools

namespace nytr::tools {
namespace {

// The photon_map integrator's passes and one whole-image tile, as nytr-render runs them locally.
std::vector<Color> photon_map_image(const std::string& scene, int* passes) {
  auto w = world::build_world(scene::load_scene(scene, {}));
  std::unique_ptr<integrators::Integrator> integ = integrators::configure(w->desc);
  integ->attach(*w);
  *passes = 0;
  while (auto pass = integ->next_pass()) {
    std::vector<std::vector<uint8_t>> results(pass->tasks);
    for (uint32_t t = 0; t < pass->tasks; ++t) results[t] = integ->run_pass_task(*w, t);
    integ->finish_pass(*w, std::move(results), 1);
    ++*passes;
  }
  film::Film film(film::FilmLayout{w->desc.film.width, w->desc.film.height, {}, false});
  integrators::Splats splats;
  integrators::TileStats stats;
  integrators::TileOutput out{film, splats, stats};
  integ->render_tile(*w, {0, 0, w->desc.film.width, w->desc.film.height, 0, uint32_t(w->desc.film.spp)}, out);
  std::vector<Color> px;
  for (int y = 0; y < w->desc.film.height; ++y)
    for (int x = 0; x < w->desc.film.width; ++x) px.push_back(film.beauty(x, y));
  return px;
}

}  // namespace

// --irradiance stores Christensen's records made with the scene's photon_map settings; photon_map
// then reads them instead of computing them in a preparation pass, and renders the same bits.
// Records made with other settings are not used (computed again).
TEST(PhotonsTool, IrradianceRecordsAreStoredAndReadInsteadOfComputed) {
  test::ScratchDir dir;
  const std::string base = write_scene(dir, kLight);
  std::string text = read_file_text(base);
  const std::string integ =
      R"("integrator": {"type": "photon_map", "photons": "map.nyp", "precomputed_irradiance": true,
                                "k": 30, "irradiance_stride": 2, "gather_rays": 2},)";
  text.insert(text.find('{') + 1, integ);
  test::write_text(dir / "pm.json", text);
  PhotonsCommand c;
  c.input = dir / "pm.json";
  c.photons = 3000;
  c.caustic_photons = 0;
  c.output = dir / "map.nyp";
  c.threads = 1;
  EXPECT_EQ(run_photons(c), 0);
  {
    photons::PhotonMapFile f = photons::PhotonMapFile::open(dir / "map.nyp");
    EXPECT_EQ(f.irradiance().size(), 0u);  // without --irradiance: none
  }
  int computed_passes = 0, read_passes = 0;
  const std::vector<Color> computed = photon_map_image(dir / "pm.json", &computed_passes);
  EXPECT_EQ(computed_passes, 1);  // the records' pass
  c.irradiance = true;
  EXPECT_EQ(run_photons(c), 0);
  photons::PhotonMapFile f = photons::PhotonMapFile::open(dir / "map.nyp");
  EXPECT_GT(f.irradiance().size(), 500u);  // every second of >= 3000 photons, most found again
  EXPECT_EQ(f.info().irradiance["stride"], 2);
  EXPECT_EQ(f.info().irradiance["k"], 30);
  const std::vector<Color> read = photon_map_image(dir / "pm.json", &read_passes);
  EXPECT_EQ(read_passes, 0);
  ASSERT_EQ(read.size(), computed.size());
  EXPECT_EQ(std::memcmp(read.data(), computed.data(), read.size() * sizeof(Color)), 0)
      << "the stored records render otherwise than computed ones";
  // Another k: the file's records do not apply.
  text.replace(text.find("\"k\": 30"), 7, "\"k\": 31");
  test::write_text(dir / "pm31.json", text);
  int other_passes = 0;
  (void)photon_map_image(dir / "pm31.json", &other_passes);
  EXPECT_EQ(other_passes, 1);
}

}  // namespace nytr::tools
