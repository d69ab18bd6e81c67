// The film's PNG previews, encoded with libpng (small and quick to load: PNGs are written on every
// run, so they do not go through the image plugin, imageio.h).
#include <png.h>

#include <algorithm>
#include <atomic>
#include <bit>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <limits>

#include "core/check.h"
#include "core/error.h"
#include "core/file.h"
#include "film/effect_frame.h"
#include "film/film.h"

namespace nytr::film {

namespace {

// IEC 61966-2-1 transfer curve, rounded to 8 bits: the definition srgb8 must equal.
uint8_t srgb8_by_formula(float linear) {
  float v = std::isnan(linear) ? 0.f : std::clamp(linear, 0.f, 1.f);
  float s = v <= 0.0031308f ? 12.92f * v : 1.055f * std::pow(v, 1.f / 2.4f) - 0.055f;
  return uint8_t(std::lround(std::clamp(s, 0.f, 1.f) * 255.f));
}

// The codes by float bit pattern: bucket b holds the floats whose bits >> kShift equal b (a relative
// width of 2^-8, finer than any step between two codes, so a bucket holds at most one step). Per
// bucket: the code at its first float, and the first float with the next code (+inf when the step
// is in another bucket). Both are found with the formula itself, by bisection over the bit
// patterns (ordered like the values for non-negative floats), so the table reproduces it exactly.
struct SrgbTable {
  static constexpr int kShift = 15;
  static constexpr uint32_t kBuckets = (0x3f800000u >> kShift) + 1;  // up to 1.0f
  uint8_t base[kBuckets];
  float step[kBuckets];
  SrgbTable() {
    for (uint32_t b = 0; b < kBuckets; ++b) {
      const uint32_t first = b << kShift, last = std::min(((b + 1) << kShift) - 1, 0x3f800000u);
      base[b] = srgb8_by_formula(std::bit_cast<float>(first));
      step[b] = std::numeric_limits<float>::infinity();
      const uint8_t end = srgb8_by_formula(std::bit_cast<float>(last));
      NYTR_CHECK_MSG(end - base[b] <= 1, "film: sRGB table bucket with two code steps");
      if (end == base[b]) continue;
      uint32_t lo = first, hi = last;  // code(lo) == base < code(hi)
      while (hi - lo > 1) {
        uint32_t mid = lo + (hi - lo) / 2;
        (srgb8_by_formula(std::bit_cast<float>(mid)) > base[b] ? hi : lo) = mid;
      }
      step[b] = std::bit_cast<float>(hi);
    }
  }
};

// Writes 8-bit RGB rows (from the top) to `file` as a PNG tagged sRGB; OutputError naming `target`.
void encode_png(const std::string& file, int w, int h, const uint8_t* rgb, const std::string& target) {
  FILE* fp = std::fopen(file.c_str(), "wb");
  if (!fp) throw OutputError(target, "cannot write PNG: cannot open the temporary file");
  std::string error;
  png_structp png = png_create_write_struct(
      PNG_LIBPNG_VER_STRING, &error,
      [](png_structp p, png_const_charp msg) {
        *static_cast<std::string*>(png_get_error_ptr(p)) = msg;
        png_longjmp(p, 1);
      },
      nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_write_struct(&png, nullptr);
    std::fclose(fp);
    throw OutputError(target, "cannot write PNG: out of memory");
  }
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(fp);
    throw OutputError(target, "cannot write PNG: " + error);
  }
  png_init_io(png, fp);
  // Previews: the quickest deflate level and one row filter (files somewhat larger than with the
  // defaults, written several times faster: a 1920x1080 preview is re-written at every re-tune).
  png_set_compression_level(png, 1);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);  // one filter: no per-row trial of all five
  png_set_IHDR(png, info, png_uint_32(w), png_uint_32(h), 8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_sRGB_gAMA_and_cHRM(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
  png_write_info(png, info);
  for (int y = 0; y < h; ++y) png_write_row(png, rgb + size_t(y) * size_t(w) * 3);
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  if (std::fclose(fp) != 0) throw OutputError(target, "cannot write PNG: the file could not be completed");
}

std::atomic<float> g_exposure{0.f};
std::atomic<int> g_view{int(ViewTransform::standard)};

// The sigmoid of the filmic view over t in [0, 1] (the log encoding), normalised to f(0) = 0,
// f(1) = 1: a logistic of slope kSlope centred so that middle grey (t = 10 / 16.5) lands near its
// sRGB code (0.46).
constexpr float kLogMin = -10.f, kLogMax = 6.5f, kSlope = 7.5f, kCentre = 0.64f;
float logistic(float t) { return 1.f / (1.f + std::exp(-kSlope * (t - kCentre))); }
float filmic_curve(float t) {
  static const float lo = logistic(0.f), hi = logistic(1.f);
  return (logistic(std::clamp(t, 0.f, 1.f)) - lo) / (hi - lo);
}
float srgb_decode(float s) { return s <= 0.04045f ? s / 12.92f : std::pow((s + 0.055f) / 1.055f, 2.4f); }

// Encodes 8-bit sRGB of colour(x, y) (rows from the top) as a PNG through AtomicOutput.
template <class ColourAt>
void write_srgb_png(const std::string& path, int w, int h, ColourAt colour) {
  std::vector<uint8_t> pixels(size_t(w) * size_t(h) * 3);
  const PreviewSettings settings = preview_settings();
  const bool identity = settings.exposure == 0.f && settings.view == ViewTransform::standard;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      Color c = identity ? colour(x, y) : preview_transform(colour(x, y), settings);
      uint8_t* p = &pixels[(size_t(y) * size_t(w) + size_t(x)) * 3];
      p[0] = srgb8(c.r);
      p[1] = srgb8(c.g);
      p[2] = srgb8(c.b);
    }
  AtomicOutput out(path);
  encode_png(out.temp_path(), w, h, pixels.data(), path);
  out.commit();
}

}  // namespace

void set_preview_settings(const PreviewSettings& settings) {
  g_exposure = settings.exposure;
  g_view = int(settings.view);
}

PreviewSettings preview_settings() { return {g_exposure.load(), ViewTransform(g_view.load())}; }

std::string to_string(ViewTransform view) { return view == ViewTransform::filmic ? "filmic" : "standard"; }

ViewTransform parse_view_transform(const std::string& name) {
  if (name == "standard") return ViewTransform::standard;
  if (name == "filmic") return ViewTransform::filmic;
  throw UsageError("--view takes standard or filmic (got '" + name + "')");
}

std::string preview_description(const PreviewSettings& settings) {
  char ev[32];
  std::snprintf(ev, sizeof ev, "%g", double(settings.exposure));
  return to_string(settings.view) + ", exposure " + ev + " EV";
}

Color preview_transform(Color c, const PreviewSettings& settings) {
  c *= std::exp2(settings.exposure);
  if (settings.view == ViewTransform::standard) return c;
  // Filmic: desaturate 15 % towards the mean (bright saturated light goes to white as on film),
  // then per channel log2 about middle grey, the sigmoid, and back to the linear value whose sRGB
  // code is the sigmoid's output.
  Color out;
  for (int k = 0; k < 3; ++k) {
    float v = std::isnan(c[k]) ? 0.f : std::max(c[k], 0.f);
    out[k] = v;
  }
  const float mean = (out.r + out.g + out.b) / 3.f;
  for (int k = 0; k < 3; ++k) {
    const float v = 0.85f * out[k] + 0.15f * mean;
    const float t = (std::log2(std::max(v, 1e-10f) / 0.18f) - kLogMin) / (kLogMax - kLogMin);
    out[k] = srgb_decode(filmic_curve(t));
  }
  return out;
}

uint8_t srgb8(float linear) {
  static const SrgbTable table;
  if (!(linear > 0.f)) return 0;  // also NaN
  if (linear >= 1.f) return 255;
  const uint32_t b = std::bit_cast<uint32_t>(linear) >> SrgbTable::kShift;
  return uint8_t(table.base[b] + (linear >= table.step[b]));
}

void Film::write_png(const std::string& path) const {
  write_srgb_png(path, rect_.width(), rect_.height(), [&](int x, int y) { return beauty(x + rect_.x0, y + rect_.y0); });
}

void write_rgba_png(const std::string& path, int width, int height, std::span<const float> rgba) {
  NYTR_CHECK(width > 0 && height > 0 && rgba.size() == size_t(width) * size_t(height) * 4);
  write_srgb_png(path, width, height, [&](int x, int y) {
    const float* p = &rgba[(size_t(y) * size_t(width) + size_t(x)) * 4];
    return Color(p[0], p[1], p[2]);
  });
}

}  // namespace nytr::film
