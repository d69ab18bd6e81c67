#include "imageio/imageio.h"

#include <dlfcn.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "core/error.h"

namespace fs = std::filesystem;
using namespace nytr;

namespace {

fs::path scratch(const std::string& name) {
  fs::path d = fs::temp_directory_path() / ("nytr_imageio_" + std::to_string(getpid()));
  fs::create_directories(d);
  return d / name;
}

// A 2x2 binary PPM: red, green / blue, white (rows from the top).
std::string four_texel_image() {
  const uint8_t px[12] = {255, 0, 0, 0, 255, 0, 0, 0, 255, 255, 255, 255};
  std::string path = scratch("four.ppm").string();
  std::ofstream f(path, std::ios::binary);
  f << "P6\n2 2\n255\n";
  f.write(reinterpret_cast<const char*>(px), sizeof px);
  return path;
}

}  // namespace

TEST(ImageIO, ImagesAreReadWhole) {
  std::string path = four_texel_image(), error;
  imageio::ImageSpec spec;
  std::vector<float> px;
  ASSERT_TRUE(imageio::backend().read(path, &spec, &px, &error)) << error;
  EXPECT_EQ(spec.width, 2);
  EXPECT_EQ(spec.height, 2);
  EXPECT_EQ(spec.channels, 3);
  EXPECT_FALSE(spec.is_float);
  ASSERT_EQ(px.size(), 12u);
  EXPECT_EQ(px[0], 1.f);   // red
  EXPECT_EQ(px[4], 1.f);   // green
  EXPECT_EQ(px[8], 1.f);   // blue (bottom left)
  EXPECT_EQ(px[11], 1.f);  // white
  EXPECT_EQ(px[1], 0.f);
  fs::remove_all(fs::path(path).parent_path());
}

TEST(ImageIO, TextureCacheLooksUpTexels) {
  std::string path = four_texel_image(), error;
  auto cache = imageio::backend().texture_cache();
  imageio::ImageSpec spec;
  ASSERT_TRUE(cache->spec(path, &spec, &error)) << error;
  EXPECT_EQ(spec.width, 2);
  void* h = cache->handle(path);
  ASSERT_NE(h, nullptr);
  float out[3];
  // Closest texel at the centre of the top-right texel (t runs down): green.
  ASSERT_TRUE(cache->texture(h, 3, 1, 0.75f, 0.25f, 0.f, 0.f, 0.f, 0.f, 3, out));
  EXPECT_FLOAT_EQ(out[0], 0.f);
  EXPECT_FLOAT_EQ(out[1], 1.f);
  // Bilinear in the middle: the mean of the four.
  ASSERT_TRUE(cache->texture(h, 2, 1, 0.5f, 0.5f, 0.f, 0.f, 0.f, 0.f, 3, out));
  EXPECT_NEAR(out[0], 0.5f, 1e-6f);
  EXPECT_NEAR(out[2], 0.5f, 1e-6f);
  fs::remove_all(fs::path(path).parent_path());
}

TEST(ImageIO, UnreadableFilesSayWhy) {
  std::string error;
  imageio::ImageSpec spec;
  std::vector<float> px;
  EXPECT_FALSE(imageio::backend().read("/nonexistent/x.png", &spec, &px, &error));
  EXPECT_FALSE(error.empty());
  auto cache = imageio::backend().texture_cache();
  error.clear();
  EXPECT_FALSE(cache->spec("/nonexistent/x.png", &spec, &error));
}

TEST(ImageIO, GeoTiffCarriesTransformAndCrs) {
  std::string path = scratch("g.tif").string(), error;
  std::vector<uint8_t> r(6, 10), g(6, 20), b(6, 30), a(6, 255);
  const std::string wkt =
      "GEOGCS[\"WGS 84\",DATUM[\"WGS_1984\",SPHEROID[\"WGS 84\",6378137,298.257223563]],PRIMEM[\"Greenwich\",0],"
      "UNIT[\"degree\",0.0174532925199433]]";
  ASSERT_TRUE(imageio::backend().write_geotiff(path, 3, 2, {r.data(), g.data(), b.data(), a.data()},
                                               {10.0, 0.5, 0.0, 50.0, 0.0, -0.5}, wkt, "test", &error))
      << error;
  imageio::ImageSpec spec;
  std::vector<float> px;
  ASSERT_TRUE(imageio::backend().read(path, &spec, &px, &error)) << error;
  EXPECT_EQ(spec.width, 3);
  EXPECT_EQ(spec.channels, 4);
  EXPECT_NEAR(px[1], 20.f / 255.f, 1e-6f);
  EXPECT_FALSE(imageio::backend().write_geotiff(path + "2", 3, 2, {r.data(), g.data(), b.data(), a.data()},
                                                {0, 1, 0, 0, 0, -1}, "not wkt", "test", &error));
  EXPECT_NE(error.find("CRS"), std::string::npos) << error;
  fs::remove_all(fs::path(path).parent_path());
}

TEST(ImageIO, AnExplicitPluginIsTheOnlyOneTried) {
  // Each test runs in its own process (gtest_discover_tests), so the plugin is not loaded yet here.
  setenv("NYTR_IMAGEIO_PLUGIN", "/nonexistent/libnytr_imageio.so", 1);
  try {
    imageio::backend();
    ADD_FAILURE() << "loaded a plugin that does not exist";
  } catch (const RuntimeError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/libnytr_imageio.so: no such file"), std::string::npos)
        << e.what();
  }
  // A shared library that is not the plugin: the C library this test runs on.
  Dl_info info;
  ASSERT_NE(dladdr(reinterpret_cast<void*>(&std::getenv), &info), 0);
  ASSERT_NE(info.dli_fname, nullptr);
  setenv("NYTR_IMAGEIO_PLUGIN", info.dli_fname, 1);
  try {
    imageio::backend();
    ADD_FAILURE() << "took " << info.dli_fname << " for the plugin";
  } catch (const RuntimeError& e) {
    EXPECT_NE(std::string(e.what()).find("not a nytr image plugin"), std::string::npos) << e.what();
  }
  unsetenv("NYTR_IMAGEIO_PLUGIN");
  EXPECT_NO_THROW(imageio::backend());  // a failed load is retried
}
