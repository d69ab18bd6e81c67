#include "imageio/image.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "imageio/imageio.h"

namespace nytr::imageio {

Color Image::lookup(Vec2 uv) const {
  // Repeat wrap, bilinear between texel centres; v = 0 is the bottom row.
  float x = uv.x * float(width) - 0.5f;
  float y = (1.f - uv.y) * float(height) - 0.5f;
  float fx = std::floor(x), fy = std::floor(y);
  float tx = x - fx, ty = y - fy;
  auto wrap = [](long i, int n) {
    long m = i % n;
    return int(m < 0 ? m + n : m);
  };
  int x0 = wrap(long(fx), width), x1 = wrap(long(fx) + 1, width);
  int y0 = wrap(long(fy), height), y1 = wrap(long(fy) + 1, height);
  auto at = [&](int xi, int yi) {
    const float* p = &rgb[(size_t(yi) * size_t(width) + size_t(xi)) * 3];
    return Color(p[0], p[1], p[2]);
  };
  return (at(x0, y0) * (1 - tx) + at(x1, y0) * tx) * (1 - ty) + (at(x0, y1) * (1 - tx) + at(x1, y1) * tx) * ty;
}

Color Image::average() const {
  double s[3] = {0, 0, 0};
  for (size_t i = 0; i < rgb.size(); i += 3)
    for (int c = 0; c < 3; ++c) s[c] += rgb[i + size_t(c)];
  double n = std::max<double>(1, double(rgb.size() / 3));
  return Color(float(s[0] / n), float(s[1] / n), float(s[2] / n));
}

std::shared_ptr<const Image> ImageCache::load(const std::string& path, const std::string& colorspace,
                                              const std::string& file, const std::string& where) {
  std::string key = path + "|" + colorspace;
  if (auto it = images_.find(key); it != images_.end()) return it->second;
  if (colorspace != "auto" && colorspace != "srgb" && colorspace != "linear")
    throw InputError(file, where, "colorspace must be auto, srgb or linear (got '" + colorspace + "')");
  ImageSpec spec;
  std::vector<float> raw;
  std::string err;
  if (!backend().read(path, &spec, &raw, &err))
    throw InputError(file, where, "cannot read texture '" + path + "'" + (err.empty() ? "" : ": " + err));
  if (spec.width <= 0 || spec.height <= 0 || int64_t(spec.width) * spec.height > (int64_t(1) << 28))
    throw InputError(file, where, "texture '" + path + "' has an unusable size");
  auto img = std::make_shared<Image>();
  img->width = spec.width;
  img->height = spec.height;
  img->path = path;
  const int nc = spec.channels;
  bool srgb = colorspace == "srgb";
  if (colorspace == "auto")
    srgb = spec.colorspace.empty() ? !spec.is_float : (spec.colorspace == "sRGB" || spec.colorspace == "srgb");
  img->rgb.resize(size_t(spec.width) * size_t(spec.height) * 3);
  for (size_t i = 0, n = size_t(spec.width) * size_t(spec.height); i < n; ++i) {
    for (int c = 0; c < 3; ++c) {
      float v = raw[i * size_t(nc) + size_t(std::min(c, nc - 1 < 2 ? 0 : c))];
      if (!std::isfinite(v)) v = 0.f;
      img->rgb[i * 3 + size_t(c)] = srgb ? srgb_to_linear(v) : v;
    }
  }
  images_[key] = img;
  return img;
}

}  // namespace nytr::imageio
