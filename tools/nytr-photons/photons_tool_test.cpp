// nytr-photons and nytr-irradiance as library calls: the files they write (the same bytes for any
// thread count), and their refusals (exit codes through the error types).
#include "photons_tool.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "core/file.h"
#include "irradiance/nyi.h"
#include "irradiance_tool.h"
#include "nytr_test.h"
#include "photons/nyp.h"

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
