// The film's PNG preview, in a file of its own so that programs that never write one (nytr-idiff)
// do not pull in OpenImageIO.
#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>

#include "core/check.h"
#include "core/error.h"
#include "core/file.h"
#include "film/effect_frame.h"
#include "film/film.h"

namespace nytr::film {

namespace {

inline uint8_t to_srgb8(float linear) {
  float v = std::isnan(linear) ? 0.f : std::clamp(linear, 0.f, 1.f);
  // IEC 61966-2-1 transfer curve.
  float s = v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.f / 2.4f) - 0.055f;
  return uint8_t(std::lround(std::clamp(s, 0.f, 1.f) * 255.f));
}

}  // namespace

namespace {

// Encodes 8-bit sRGB of colour(x, y) (rows from the top) as a PNG through AtomicOutput.
template <class ColourAt>
void write_srgb_png(const std::string& path, int w, int h, ColourAt colour) {
  std::vector<uint8_t> pixels(size_t(w) * size_t(h) * 3);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      Color c = colour(x, y);
      uint8_t* p = &pixels[(size_t(y) * size_t(w) + size_t(x)) * 3];
      p[0] = to_srgb8(c.r);
      p[1] = to_srgb8(c.g);
      p[2] = to_srgb8(c.b);
    }
  AtomicOutput out(path);
  auto png = OIIO::ImageOutput::create("png");
  if (!png) throw OutputError(path, "OpenImageIO has no PNG writer: " + OIIO::geterror());
  OIIO::ImageSpec spec(w, h, 3, OIIO::TypeDesc::UINT8);
  spec.attribute("oiio:ColorSpace", "sRGB");
  if (!png->open(out.temp_path(), spec) || !png->write_image(OIIO::TypeDesc::UINT8, pixels.data()) || !png->close())
    throw OutputError(path, "cannot write PNG: " + png->geterror());
  out.commit();
}

}  // namespace

void Film::write_png(const std::string& path) const {
  write_srgb_png(path, rect_.width(), rect_.height(), [&](int x, int y) { return beauty(x + rect_.x0, y + rect_.y0); });
}

void write_rgba_png(const std::string& path, int width, int height, const BigVector<float>& rgba) {
  NYTR_CHECK(width > 0 && height > 0 && rgba.size() == size_t(width) * size_t(height) * 4);
  write_srgb_png(path, width, height, [&](int x, int y) {
    const float* p = &rgba[(size_t(y) * size_t(width) + size_t(x)) * 4];
    return Color(p[0], p[1], p[2]);
  });
}

}  // namespace nytr::film
