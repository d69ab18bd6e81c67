// imageio/image.h — whole images decoded into memory: environment maps and the physical sky's
// lat-long image, which the lights module samples texel by texel.
#pragma once

#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "core/math.h"

namespace nytr::imageio {

// The sRGB transfer curve decoded (IEC 61966-2-1): an encoded value in [0, 1] to linear.
inline float srgb_to_linear(float v) { return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f); }

// A float RGB image held in memory, bilinear and repeating (uv (0,0) = bottom-left): environment
// maps, which the lights module importance-samples texel by texel. Surface textures go through
// pbs::TextureFiles (pbs/texture.h) instead.
struct Image {
  int width = 0, height = 0;
  std::vector<float> rgb;  // linear, row 0 = top
  std::string path;
  Color lookup(Vec2 uv) const;
  Color average() const;
};

// Shares decoded images (environment maps) between lights, by resolved path.
class ImageCache {
 public:
  std::shared_ptr<const Image> load(const std::string& path, const std::string& colorspace, const std::string& file,
                                    const std::string& where);

 private:
  std::map<std::string, std::shared_ptr<const Image>> images_;
};

}  // namespace nytr::imageio
