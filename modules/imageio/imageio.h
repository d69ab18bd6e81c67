// imageio/imageio.h — image files through OpenImageIO and GeoTIFFs through GDAL, loaded on first use.
//
// OpenImageIO's and GDAL's shared libraries bring about 250 others (codecs, OpenCV, database
// clients, ...); loading and relocating them costs ~0.45 s of CPU at every process start, which the
// tools that touch images only sometimes (nytr-render, nytr-effect, nytr-info, nytr-mesh) would pay on
// every run — in a re-tuning loop more than the work itself. So everything that calls those libraries
// lives in a plugin, libnytr_imageio.so, that backend() opens with dlopen the first time a texture or
// environment image is read or a GeoTIFF written. The interfaces below are all the rest of nytr sees
// of them. (PNG previews, written on every run, use libpng directly: film/film_png.cpp.)
//
// The plugin is $NYTR_IMAGEIO_PLUGIN when that is set; otherwise libnytr_imageio.so beside the
// running executable (the build puts it in bin/ with the tools), else the path it was built at.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace nytr::imageio {

struct ImageSpec {
  int width = 0, height = 0, channels = 0;
  bool is_float = false;   // float, half or double pixels
  std::string colorspace;  // the file's oiio:ColorSpace ("" when it says nothing)
  // TextureCache::spec: texels with a negative or non-finite value, which lookups see as 0.
  uint64_t clamped_texels = 0;
};

// One OpenImageIO TextureSystem: mip-mapped, filtered lookups, plain images mip-mapped on the fly.
class TextureCache {
 public:
  virtual ~TextureCache() = default;
  // The image's spec; false (and `error`, possibly empty) when it cannot be read. Every texel is
  // decoded once here: a texture is used as colour, so one with negative or non-finite values is
  // then read whole, those values set to 0, and looked up from memory (spec.clamped_texels).
  virtual bool spec(const std::string& path, ImageSpec* out, std::string* error) = 0;
  // An opaque handle for texture(), valid for the cache's life.
  virtual void* handle(const std::string& path) = 0;
  // OpenImageIO's texture(): interpolation 0..3 = smart bicubic, bicubic, bilinear, closest; wrap
  // 0..3 = periodic, clamp, black, mirror; (s, t) with t running down the image, and the footprint's
  // derivatives. Fills `channels` (1 or 3) floats; false when the lookup failed.
  virtual bool texture(void* handle, int interpolation, int wrap, float s, float t, float dsdx, float dtdx, float dsdy,
                       float dtdy, int channels, float* out) = 0;
};

class Backend {
 public:
  virtual ~Backend() = default;
  virtual std::unique_ptr<TextureCache> texture_cache() const = 0;
  // The whole first subimage as floats, all channels interleaved, rows from the top.
  virtual bool read(const std::string& path, ImageSpec* spec, std::vector<float>* pixels, std::string* error) const = 0;
  // A deflate-compressed GeoTIFF of four 8-bit planes (R, G, B, alpha) with GDAL's geotransform and
  // the CRS as WKT; `error` gets GDAL's message.
  virtual bool write_geotiff(const std::string& path, int width, int height,
                             const std::array<const uint8_t*, 4>& planes, const std::array<double, 6>& geotransform,
                             const std::string& crs_wkt, const std::string& software, std::string* error) const = 0;
};

// The plugin's backend, loaded on the first call (thread-safe) and kept for the process's life.
// Throws RuntimeError naming the paths tried when it cannot be loaded.
const Backend& backend();

}  // namespace nytr::imageio

// The plugin's one entry point.
extern "C" const nytr::imageio::Backend* nytr_imageio_backend_v1();
