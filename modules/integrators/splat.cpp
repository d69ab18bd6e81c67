#include "integrators/splat.h"

#include <cmath>

#include "film/film.h"
#include "integrators/wire.h"

namespace nytr::integrators {

namespace {

constexpr char kMagic[4] = {'N', 'Y', 'S', 'P'};
constexpr uint32_t kVersion = 1;
constexpr double kScale = 16777216.0;             // 2^24: fixed-point units per radiance unit
constexpr double kLimit = 1152921504606846976.0;  // 2^60: largest magnitude of one splat, in units

}  // namespace

void Splats::add(int x, int y, const Color& L, Category category, int group, int layer) {
  records_.push_back({uint32_t(x),
                      uint32_t(y),
                      {L.r, L.g, L.b},
                      uint8_t(layer >= 0 ? 3 : 1),
                      uint8_t(category),
                      int16_t(group),
                      int16_t(layer)});
}

void Splats::add_layer_only(int x, int y, const Color& L, int layer) {
  records_.push_back({uint32_t(x), uint32_t(y), {L.r, L.g, L.b}, 2, 0, -1, int16_t(layer)});
}

std::vector<uint8_t> Splats::serialize() const {
  wire::Writer w;
  w.put_bytes(kMagic, 4);
  w.put(kVersion);
  w.put(uint64_t(records_.size()));
  for (const Record& r : records_) {
    w.put(r.x);
    w.put(r.y);
    for (float v : r.L) w.put(v);
    w.put(r.flags);
    w.put(r.category);
    w.put(r.group);
    w.put(r.layer);
  }
  w.finish();
  return std::move(w.bytes);
}

Splats Splats::deserialize(const uint8_t* data, size_t size, int width, int height, int groups, int layers) {
  wire::Reader r(data, size, "splat data", kMagic);
  if (r.get<uint32_t>("version") != kVersion) r.fail("unsupported splat data version");
  uint64_t n = r.get<uint64_t>("record count");
  constexpr size_t kRecordBytes = 4 + 4 + 12 + 1 + 1 + 2 + 2;
  if (n > r.left() / kRecordBytes) r.fail("record count " + std::to_string(n) + " exceeds the data");
  Splats s;
  s.records_.reserve(size_t(n));
  for (uint64_t i = 0; i < n; ++i) {
    Record rec;
    rec.x = r.get<uint32_t>("x");
    rec.y = r.get<uint32_t>("y");
    if (rec.x >= uint32_t(width) || rec.y >= uint32_t(height)) r.fail("splat outside the image");
    for (float& v : rec.L) v = r.get<float>("value");
    rec.flags = r.get<uint8_t>("flags");
    rec.category = r.get<uint8_t>("category");
    rec.group = r.get<int16_t>("group");
    rec.layer = r.get<int16_t>("layer");
    if (rec.flags == 0 || rec.flags > 3 || rec.category > 2) r.fail("bad splat flags or category");
    if (rec.group < -1 || rec.group >= groups) r.fail("light group out of range");
    if ((rec.flags & 2) ? (rec.layer < 0 || rec.layer >= layers) : rec.layer != -1) r.fail("layer out of range");
    s.records_.push_back(rec);
  }
  r.expect_end();
  return s;
}

SplatImage::SplatImage(int width, int height, int groups, std::vector<std::string> layers)
    : width_(width), height_(height), groups_(groups), layers_(std::move(layers)) {}

void SplatImage::add(const Splats& s) {
  if (s.empty()) return;
  if (sums_.empty()) sums_.assign(size_t(width_) * size_t(height_) * stride(), 0);
  for (const Splats::Record& r : s.records()) {
    __int128 v[3];
    bool ok = true;
    for (int c = 0; c < 3; ++c) {
      double d = double(r.L[c]) * kScale;
      if (!(std::abs(d) < kLimit)) {
        ok = false;
        break;
      }
      v[c] = __int128(std::llround(d));
    }
    if (!ok) {
      ++dropped_;
      continue;
    }
    __int128* p = &sums_[(size_t(r.y) * size_t(width_) + size_t(r.x)) * stride()];
    auto add3 = [&](size_t offset) {
      for (int c = 0; c < 3; ++c) p[offset + size_t(c)] += v[c];
    };
    if (r.flags & 1) {
      add3(0);
      add3(3 + 3 * size_t(r.category));
      if (r.group >= 0) add3(12 + 3 * size_t(r.group));
    }
    if (r.flags & 2) add3(12 + 3 * size_t(groups_) + 3 * size_t(r.layer));
  }
}

namespace {
Color to_color(const __int128* p) {
  return Color(float(double(p[0]) / kScale), float(double(p[1]) / kScale), float(double(p[2]) / kScale));
}
}  // namespace

void SplatImage::add_to(film::Film& film) const {
  if (sums_.empty()) return;
  std::vector<Color> groups(static_cast<size_t>(groups_));
  const film::PixelRect& rect = film.rect();
  for (int y = rect.y0; y < rect.y1; ++y)
    for (int x = rect.x0; x < rect.x1; ++x) {
      const __int128* p = &sums_[(size_t(y) * size_t(width_) + size_t(x)) * stride()];
      film::SampleRecord s;
      s.L = to_color(p);
      s.emission = to_color(p + 3);
      s.direct = to_color(p + 6);
      s.indirect = to_color(p + 9);
      for (int g = 0; g < groups_; ++g) groups[size_t(g)] = to_color(p + 12 + 3 * g);
      s.light_groups = groups.empty() ? nullptr : groups.data();
      film.add_radiance(x, y, s);
    }
}

Color SplatImage::layer_value(int layer, int x, int y, double samples) const {
  if (sums_.empty() || !(samples > 0)) return Color(0.f);
  const __int128* p =
      &sums_[(size_t(y) * size_t(width_) + size_t(x)) * stride() + 12 + 3 * size_t(groups_) + 3 * size_t(layer)];
  return Color(float(double(p[0]) / kScale / samples), float(double(p[1]) / kScale / samples),
               float(double(p[2]) / kScale / samples));
}

Color SplatImage::beauty_sum(int x, int y) const {
  if (sums_.empty()) return Color(0.f);
  return to_color(&sums_[(size_t(y) * size_t(width_) + size_t(x)) * stride()]);
}

}  // namespace nytr::integrators
