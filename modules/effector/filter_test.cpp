// Path C's filter (effector/filter.h): noise on a surface falls, edges between objects and between
// differently facing surfaces stay sharp, texture (albedo) detail survives demodulation, and the
// result does not depend on the thread count.
#include "effector/filter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <utility>

#include "film/film.h"
#include "sampling/hash.h"

using namespace nytr;
using namespace nytr::effector;

namespace {

float noise(size_t i, int k) {
  return 2.f * sampling::bits_to_unit_float(uint32_t(sampling::hash(uint64_t(i), uint64_t(k)))) - 1.f;
}

// Pixel (x, y) of a covered plane 5 units away facing the camera (+Z), 0.01 apart; no light yet.
film::EffectPixel plane_pixel(int x, int y) {
  film::EffectPixel p{};
  p.P[0] = float(x) * 0.01f;
  p.P[1] = float(y) * 0.01f;
  p.depth = 5.f;
  p.alpha = 1.f;
  p.N[2] = film::float_to_half(1.f);
  return p;
}

// 64 x 32: object 0 on the left half, a plane facing +Z; object 1 on the right, columns 32-47 facing
// +Z and 48-63 facing +X (a crease). Direct diffuse light: 0.3 left, 0.8 right of 32, 0.5 beyond the
// crease; albedo 0.5, or a checker of 0.2 / 0.8 on the left half's top rows (texture). The measured
// light is the truth times (1 + 0.25 u), u uniform in [-1, 1] (about what 32 spp leave).
struct Scene {
  film::EffectFrame frame;
  std::vector<Color> truth;  // direct diffuse per pixel
};

Scene make_scene() {
  Scene s;
  film::EffectFrame& f = s.frame;
  f.width = 64;
  f.height = 32;
  f.has_breakdown = true;
  const size_t n = 64 * 32;
  f.pixels.resize(n);
  s.truth.resize(n);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 64; ++x) {
      const size_t i = size_t(y) * 64 + size_t(x);
      film::EffectPixel& p = f.pixels[i];
      p = film::EffectPixel{};
      const bool crease = x >= 48;
      Vec3 N = crease ? Vec3(1, 0, 0) : Vec3(0, 0, 1);
      Vec3 P =
          crease ? Vec3(0.48f, float(y) * 0.01f, -float(x - 48) * 0.01f) : Vec3(float(x) * 0.01f, float(y) * 0.01f, 0);
      p.P[0] = P.x;
      p.P[1] = P.y;
      p.P[2] = P.z;
      p.depth = 5.f - P.z;
      p.object_id = p.material_id = x < 32 ? 0 : 1;
      p.alpha = 1.f;
      for (int k = 0; k < 3; ++k) p.N[k] = film::float_to_half(N[k]);
      const float a = (x < 32 && y < 8) ? (((x / 2 + y / 2) % 2) ? 0.8f : 0.2f) : 0.5f;
      for (int k = 0; k < 3; ++k) p.fx[5][k] = film::float_to_half(a);
      const float light = x < 32 ? 0.3f : crease ? 0.5f : 0.8f;  // irradiance / pi
      const Color t(light * a);
      s.truth[i] = t;
      const float m = 1.f + 0.25f * noise(i, 0);
      for (int k = 0; k < 3; ++k) {
        p.fx[0][k] = film::float_to_half(t[k] * m);
        p.fx[4][k] = film::float_to_half(t[k] * m);
        p.rgb[k] = t[k] * m;
      }
    }
  return s;
}

Color direct_diffuse(const film::EffectFrame& f, size_t i) { return film::EffectFrame::color(f.pixels[i].fx[0]); }

}  // namespace

TEST(Filter, ReducesNoiseAndKeepsEdges) {
  Scene s = make_scene();
  auto rmse = [&](const film::EffectFrame& f) {
    double e = 0;
    for (size_t i = 0; i < s.truth.size(); ++i) {
      const double d = direct_diffuse(f, i).r - s.truth[i].r;
      e += d * d;
    }
    return std::sqrt(e / double(s.truth.size()));
  };
  const double before = rmse(s.frame);
  film::EffectFrame f = s.frame;
  filter_frame(f, FilterOptions{}, 2);
  const double after = rmse(f);
  EXPECT_LT(after, before / 4) << before << " -> " << after;
  // Beside the object edge (x = 31 | 32) and the crease (47 | 48): each side keeps its own light.
  for (int y = 8; y < 32; ++y)
    for (int x : {30, 31, 32, 33, 46, 47, 48, 49}) {
      const size_t i = size_t(y) * 64 + size_t(x);
      EXPECT_NEAR(direct_diffuse(f, i).r, s.truth[i].r, 0.2f * s.truth[i].r) << x << "," << y;
    }
  // The texture's checker survives: demodulated light is filtered, the albedo multiplied back.
  for (int y = 1; y < 7; ++y)
    for (int x = 2; x < 28; ++x) {
      const size_t i = size_t(y) * 64 + size_t(x);
      EXPECT_NEAR(direct_diffuse(f, i).r, s.truth[i].r, 0.3f * s.truth[i].r) << x << "," << y;
    }
  // The beauty is filtered too; ids, depth and albedo are not touched.
  for (size_t i = 0; i < s.truth.size(); ++i) {
    EXPECT_EQ(f.pixels[i].object_id, s.frame.pixels[i].object_id);
    EXPECT_EQ(f.pixels[i].depth, s.frame.pixels[i].depth);
    EXPECT_EQ(f.pixels[i].fx[5][0], s.frame.pixels[i].fx[5][0]);
  }
}

TEST(Filter, ResultDoesNotDependOnThreads) {
  Scene s = make_scene();
  film::EffectFrame a = s.frame, b = s.frame;
  filter_frame(a, FilterOptions{}, 1);
  filter_frame(b, FilterOptions{}, 3);
  for (size_t i = 0; i < s.truth.size(); ++i)
    for (int l = 0; l < 6; ++l)
      for (int k = 0; k < 3; ++k) ASSERT_EQ(a.pixels[i].fx[l][k], b.pixels[i].fx[l][k]);
}

TEST(Filter, BackgroundPixelsAreLeftAlone) {
  Scene s = make_scene();
  for (auto& p : s.frame.pixels) {
    p.object_id = film::kBackgroundId;
    p.depth = INFINITY;
  }
  film::EffectFrame f = s.frame;
  filter_frame(f);
  for (size_t i = 0; i < s.truth.size(); ++i) ASSERT_EQ(f.pixels[i].rgb[0], s.frame.pixels[i].rgb[0]);
}

// A fine texture (a different albedo in every pixel) does not stop the filter on the demodulated
// light: the light is as well denoised as on the same surface without texture, while the beauty
// (filtered as it is, texture included) keeps its texture.
TEST(Filter, TextureDoesNotShrinkTheDemodulatedFootprint) {
  auto make = [](bool textured) {
    film::EffectFrame f;
    f.width = f.height = 64;
    f.has_breakdown = true;
    f.pixels.resize(64 * 64);
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x) {
        const size_t i = size_t(y) * 64 + size_t(x);
        film::EffectPixel& p = f.pixels[i];
        p = plane_pixel(x, y);
        const float a = textured ? 0.5f + 0.4f * noise(i, 7) : 0.5f;
        for (int k = 0; k < 3; ++k) p.fx[5][k] = film::float_to_half(a);
        const float light = 0.4f * a * (1.f + 0.25f * noise(i, 0));
        for (int k = 0; k < 3; ++k) {
          p.fx[0][k] = film::float_to_half(light);
          p.rgb[k] = light;
        }
      }
    return f;
  };
  // RMS error of the demodulated direct light (truth 0.4) and of the beauty (truth 0.4 a).
  auto rmse = [](const film::EffectFrame& f, bool beauty) {
    double e = 0;
    for (const film::EffectPixel& p : f.pixels) {
      const float a = film::half_to_float(p.fx[5][0]);
      const double d = beauty ? p.rgb[0] - 0.4f * a : film::half_to_float(p.fx[0][0]) / a - 0.4f;
      e += d * d;
    }
    return std::sqrt(e / double(f.pixels.size()));
  };
  film::EffectFrame plain = make(false), textured = make(true);
  const double before = rmse(textured, false);
  filter_frame(plain);
  filter_frame(textured);
  const double plain_after = rmse(plain, false), textured_after = rmse(textured, false);
  EXPECT_LT(textured_after, before / 4) << before << " -> " << textured_after;
  EXPECT_LT(textured_after, 1.5 * plain_after) << plain_after << " (plain) vs " << textured_after;
  // The beauty is not demodulated: the albedo edges keep its texture (each pixel its own, within
  // the noise it started with, 0.25 / sqrt(3) of the truth).
  EXPECT_LT(rmse(textured, true), 0.4 * 0.5 * 0.25 / std::sqrt(3.0)) << rmse(textured, true);
}

// Path-traced indirect light is skewed noise: mostly dim samples and a few bright paths. The filter
// keeps its mean (the image's energy): here 64 x 64 pixels of a plane whose demodulated indirect
// light is 0.1 (± 50 %) with probability 0.95 and 1.9 else, as few-spp indirect light looks; the
// filtered mean is compared with the input's own mean.
TEST(Filter, SkewedNoiseKeepsItsMean) {
  film::EffectFrame f;
  f.width = f.height = 64;
  f.has_breakdown = true;
  f.pixels.resize(64 * 64);
  double before = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const size_t i = size_t(y) * 64 + size_t(x);
      film::EffectPixel& p = f.pixels[i];
      p = plane_pixel(x, y);
      const float albedo = 0.5f, direct = 0.3f;
      const float indirect = albedo * (noise(i, 3) > 0.9f ? 1.9f : 0.1f * (1.f + 0.5f * noise(i, 4)));
      before += indirect;
      for (int k = 0; k < 3; ++k) {
        p.fx[5][k] = film::float_to_half(albedo);
        p.fx[0][k] = p.fx[4][k] = film::float_to_half(direct);
        p.fx[2][k] = film::float_to_half(indirect);
        p.rgb[k] = direct + indirect;
      }
    }
  before /= double(f.pixels.size());
  auto mean_after = [&](int iterations) {
    film::EffectFrame g = f;
    FilterOptions o;
    o.iterations = iterations;
    filter_frame(g, o);
    double indirect = 0, beauty = 0;
    for (const film::EffectPixel& p : g.pixels) {
      indirect += film::half_to_float(p.fx[2][0]);
      beauty += p.rgb[0];
    }
    return std::pair(indirect / double(g.pixels.size()), beauty / double(g.pixels.size()));
  };
  // The first pass compares blurred guides with a symmetric scale: it keeps the mean (comparing the
  // raw guides, a pixel's own scale, it lost 15 %).
  const auto [one_pass, one_pass_beauty] = mean_after(1);
  EXPECT_NEAR(one_pass, before, 0.02 * before);
  EXPECT_NEAR(one_pass_beauty, 0.3 + before, 0.02 * (0.3 + before));
  // The later passes lose a little (3 % here: a bright region, after the first pass a minority of
  // blobs, takes in more of its dim surroundings than it gives them, the weights being normalised
  // per receiving pixel); the raw guides lost 27 %.
  const auto [all_passes, all_passes_beauty] = mean_after(FilterOptions{}.iterations);
  EXPECT_NEAR(all_passes, before, 0.05 * before);
  EXPECT_NEAR(all_passes_beauty, 0.3 + before, 0.05 * (0.3 + before));
}
