#include "integrators/splat.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <memory>
#include <mutex>
#include <utility>

#include "core/error.h"
#include "film/film.h"
#include "integrators/wire.h"

namespace nytr::integrators {

// A task's per-pixel sums: (pixel * triples + triple) * 3 + channel, and one bit per (pixel, triple)
// touched. Zero wherever the bit is clear; a grid goes back to the pool zeroed.
struct SplatGrid {
  int width = 0, height = 0, triples = 0;
  std::vector<int64_t> sums;
  std::vector<uint64_t> touched;
};

namespace {

constexpr char kMagic[4] = {'N', 'Y', 'S', 'P'};
constexpr uint32_t kVersion = 3;
constexpr double kScale = 16777216.0;             // 2^24: fixed-point units per radiance unit
constexpr double kLimit = 1152921504606846976.0;  // 2^60: largest magnitude of one splat, in units
constexpr size_t kRecordBytes = 4 + 4 + 12 + 1 + 1 + 2 + 2;
constexpr size_t kSumBytes = 4 + 2 + 3 * 8;

// A splat's value in fixed-point units; false (nothing to add) when a channel is not finite or too large.
bool quantize(const float L[3], int64_t v[3]) {
  for (int c = 0; c < 3; ++c) {
    const double d = double(L[c]) * kScale;
    if (!(std::abs(d) < kLimit)) return false;
    // std::llround (half away from zero) without its library call: d - trunc(d) is exact.
    const double t = std::trunc(d), f = d - t;
    v[c] = int64_t(t) + (f >= 0.5 ? 1 : 0) - (f <= -0.5 ? 1 : 0);
  }
  return true;
}

// Free sum images, zeroed. Tasks take one per Splats::set_image and give it back when their Splats
// goes; SplatImage's destructor (the end of a render) empties the pool, and taking one for another
// layout drops those of the others (a cluster node, which has no SplatImage, keeps at most one per
// concurrent task of the last render's layout).
std::mutex pool_mutex;
std::vector<std::unique_ptr<SplatGrid>> pool;

SplatGrid* take_grid(int width, int height, int triples) {
  {
    std::lock_guard<std::mutex> lock(pool_mutex);
    std::erase_if(pool, [&](const std::unique_ptr<SplatGrid>& g) {
      return g->width != width || g->height != height || g->triples != triples;
    });
    if (!pool.empty()) {
      SplatGrid* g = pool.back().release();
      pool.pop_back();
      return g;
    }
  }
  auto g = std::make_unique<SplatGrid>();
  g->width = width;
  g->height = height;
  g->triples = triples;
  const size_t n = size_t(width) * size_t(height) * size_t(triples);
  g->sums.assign(3 * n, 0);
  g->touched.assign((n + 63) / 64, 0);
  return g.release();
}

void give_back(SplatGrid* g) {
  for (size_t w = 0; w < g->touched.size(); ++w)
    for (uint64_t bits = g->touched[w]; bits; bits &= bits - 1) {
      const size_t i = w * 64 + size_t(std::countr_zero(bits));
      g->sums[3 * i] = g->sums[3 * i + 1] = g->sums[3 * i + 2] = 0;
    }
  std::fill(g->touched.begin(), g->touched.end(), 0);
  std::lock_guard<std::mutex> lock(pool_mutex);
  pool.emplace_back(g);
}

// Little-endian stores and loads at a byte pointer (wire.h's layout, without a vector call per field).
template <class T>
uint8_t* store(uint8_t* p, const T& v) {
  std::memcpy(p, &v, sizeof(T));
  return p + sizeof(T);
}
template <class T>
const uint8_t* load(const uint8_t* p, T& v) {
  std::memcpy(&v, p, sizeof(T));
  return p + sizeof(T);
}

}  // namespace

Splats::Splats(Splats&& o) noexcept { *this = std::move(o); }

Splats& Splats::operator=(Splats&& o) noexcept {
  if (this == &o) return *this;
  if (grid_) give_back(grid_);
  records_ = std::move(o.records_);
  sums_ = std::move(o.sums_);
  grid_ = std::exchange(o.grid_, nullptr);
  sums_base_ = std::exchange(o.sums_base_, nullptr);
  sums_stride_ = o.sums_stride_;
  summed_ = o.summed_;
  count_ = o.count_;
  dropped_ = o.dropped_;
  width_ = o.width_;
  height_ = o.height_;
  groups_ = o.groups_;
  layers_ = o.layers_;
  fx_ = o.fx_;
  return *this;
}

Splats::~Splats() {
  if (grid_) give_back(grid_);
}

void Splats::set_image(int width, int height, int groups, int layers, bool fx) {
  if (summed_) {
    if (width != width_ || height != height_ || groups != groups_ || layers != layers_ || fx != fx_)
      throw RuntimeError("Splats::set_image: the splats are already summed for another image");
    return;
  }
  const size_t bytes =
      size_t(std::max(width, 0)) * size_t(std::max(height, 0)) * size_t(3 + groups + layers + (fx ? 4 : 0)) * 24;
  if (width <= 0 || height <= 0 || groups < 0 || layers < 0 || bytes > kMaxSumBytes) return;
  width_ = width;
  height_ = height;
  groups_ = groups;
  layers_ = layers;
  fx_ = fx;
  grid_ = take_grid(width, height, triples());
  sums_base_ = grid_->sums.data();
  sums_stride_ = 3 * size_t(triples());
  summed_ = true;
  std::vector<Record> before = std::move(records_);
  records_.clear();
  for (const Record& r : before) sum(r);
}

void Splats::clear() {
  records_.clear();
  sums_.clear();
  if (grid_) {
    give_back(grid_);
    grid_ = take_grid(width_, height_, triples());
    sums_base_ = grid_->sums.data();
  }
  count_ = 0;
  dropped_ = 0;
}

void Splats::sum(const Record& r) {
  int64_t v[3];
  const bool bad_layer = (r.flags & 2) && (r.layer < 0 || r.layer >= layers_);
  const bool bad_fx = (r.flags & 4) && (!fx_ || r.category > 3);
  if (r.x >= uint32_t(width_) || r.y >= uint32_t(height_) || r.group < -1 || r.group >= groups_ || bad_layer ||
      bad_fx || !quantize(r.L, v)) {
    ++dropped_;
    return;
  }
  // The triples the splat adds to.
  size_t t[3];
  int n = 0;
  if (r.flags & 1) {
    t[n++] = r.category;
    if (r.group >= 0) t[n++] = 3 + size_t(r.group);
  }
  if (r.flags & 2) t[n++] = 3 + size_t(groups_) + size_t(r.layer);
  if (r.flags & 4) t[n++] = 3 + size_t(groups_) + size_t(layers_) + size_t(r.category);
  SplatGrid& g = *grid_;
  const size_t base = (size_t(r.y) * size_t(width_) + size_t(r.x)) * size_t(g.triples);
  int64_t out[3][3];
  for (int k = 0; k < n; ++k)
    for (int c = 0; c < 3; ++c)
      if (__builtin_add_overflow(g.sums[3 * (base + t[k]) + size_t(c)], v[c], &out[k][c])) {
        records_.push_back(r);  // a sum past 64 bits: the owner adds this one in 128
        return;
      }
  for (int k = 0; k < n; ++k) {
    const size_t i = base + t[k];
    for (int c = 0; c < 3; ++c) g.sums[3 * i + size_t(c)] = out[k][c];
    g.touched[i / 64] |= uint64_t(1) << (i % 64);
  }
}

template <class F>
void Splats::for_each_sum(F&& fn) const {
  if (grid_) {
    const SplatGrid& g = *grid_;
    for (size_t w = 0; w < g.touched.size(); ++w)
      for (uint64_t bits = g.touched[w]; bits; bits &= bits - 1) {
        const size_t i = w * 64 + size_t(std::countr_zero(bits));
        fn(uint32_t(i / size_t(g.triples)), uint32_t(i % size_t(g.triples)), &g.sums[3 * i]);
      }
    return;
  }
  for (const Sum& s : sums_) fn(s.pixel, uint32_t(s.triple), s.v);
}

std::vector<uint8_t> Splats::serialize() const {
  size_t sums = 0;
  for_each_sum([&](uint32_t, uint32_t, const int64_t*) { ++sums; });
  wire::Writer w;
  w.bytes.reserve(4 + 4 + 3 * 8 + records_.size() * kRecordBytes + 4 * 4 + 8 + sums * kSumBytes + 8);
  w.put_bytes(kMagic, 4);
  w.put(kVersion);
  w.put(uint64_t(count_));
  w.put(dropped_);
  w.put(uint64_t(records_.size()));
  for (const Record& r : records_) {
    uint8_t b[kRecordBytes], *p = b;
    p = store(p, r.x);
    p = store(p, r.y);
    for (float v : r.L) p = store(p, v);
    p = store(p, r.flags);
    p = store(p, r.category);
    p = store(p, r.group);
    store(p, r.layer);
    w.put_bytes(b, kRecordBytes);
  }
  for (int v : {width_, height_, groups_, layers_, int(fx_)}) w.put(uint32_t(summed_ ? v : 0));
  w.put(uint64_t(sums));
  for_each_sum([&](uint32_t pixel, uint32_t triple, const int64_t* v) {
    uint8_t b[kSumBytes], *p = b;
    p = store(p, pixel);
    p = store(p, uint16_t(triple));
    for (int c = 0; c < 3; ++c) p = store(p, v[c]);
    w.put_bytes(b, kSumBytes);
  });
  w.finish();
  return std::move(w.bytes);
}

Splats Splats::deserialize(const uint8_t* data, size_t size, int width, int height, int groups, int layers, bool fx) {
  wire::Reader r(data, size, "splat data", kMagic);
  if (r.get<uint32_t>("version") != kVersion) r.fail("unsupported splat data version");
  Splats s;
  s.count_ = size_t(r.get<uint64_t>("splat count"));
  s.dropped_ = r.get<uint64_t>("dropped count");
  const uint64_t n = r.get<uint64_t>("record count");
  if (n > r.left() / kRecordBytes) r.fail("record count " + std::to_string(n) + " exceeds the data");
  s.records_.reserve(size_t(n));
  for (uint64_t i = 0; i < n; ++i) {
    Record rec;
    const uint8_t* p = data + r.pos();
    p = load(p, rec.x);
    p = load(p, rec.y);
    for (float& v : rec.L) p = load(p, v);
    p = load(p, rec.flags);
    p = load(p, rec.category);
    p = load(p, rec.group);
    load(p, rec.layer);
    if (rec.x >= uint32_t(width) || rec.y >= uint32_t(height)) r.fail("splat outside the image");
    if (rec.flags == 4 ? (!fx || rec.category > 3) : (rec.flags == 0 || rec.flags > 3 || rec.category > 2))
      r.fail("bad splat flags or category");
    if (rec.group < -1 || rec.group >= groups) r.fail("light group out of range");
    if ((rec.flags & 2) ? (rec.layer < 0 || rec.layer >= layers) : rec.layer != -1) r.fail("layer out of range");
    r.skip(kRecordBytes);
    s.records_.push_back(rec);
  }
  const uint32_t w = r.get<uint32_t>("width"), h = r.get<uint32_t>("height");
  const uint32_t g = r.get<uint32_t>("groups"), l = r.get<uint32_t>("layers"), f = r.get<uint32_t>("fx");
  const uint64_t m = r.get<uint64_t>("sum count");
  s.summed_ = w != 0;
  if (s.summed_ && (w != uint32_t(width) || h != uint32_t(height) || g != uint32_t(groups) || l != uint32_t(layers) ||
                    f != uint32_t(fx)))
    r.fail("splats summed for a " + std::to_string(w) + "x" + std::to_string(h) + " image with " + std::to_string(g) +
           " light groups, " + std::to_string(l) + " layers and fx " + std::to_string(f) + ", not " +
           std::to_string(width) + "x" + std::to_string(height) + ", " + std::to_string(groups) + ", " +
           std::to_string(layers) + ", " + std::to_string(int(fx)));
  if (!s.summed_ && (h != 0 || g != 0 || l != 0 || f != 0 || m != 0)) r.fail("sums without an image layout");
  if (m > r.left() / kSumBytes) r.fail("sum count " + std::to_string(m) + " exceeds the data");
  if (s.summed_) {
    s.width_ = width;
    s.height_ = height;
    s.groups_ = groups;
    s.layers_ = layers;
    s.fx_ = fx;
  }
  const uint64_t pixels = uint64_t(width) * uint64_t(height), triples = uint64_t(s.triples());
  s.sums_.reserve(size_t(m));
  uint64_t last = 0;
  for (uint64_t i = 0; i < m; ++i) {
    Sum sum;
    const uint8_t* p = data + r.pos();
    p = load(p, sum.pixel);
    p = load(p, sum.triple);
    for (int64_t& v : sum.v) p = load(p, v);
    const uint64_t key = uint64_t(sum.pixel) * triples + sum.triple;
    if (sum.pixel >= pixels || sum.triple >= triples) r.fail("sum outside the image layout");
    if (i > 0 && key <= last) r.fail("sums out of order");
    last = key;
    r.skip(kSumBytes);
    s.sums_.push_back(sum);
  }
  r.expect_end();
  return s;
}

SplatImage::SplatImage(int width, int height, int groups, std::vector<std::string> layers, bool fx)
    : width_(width), height_(height), groups_(groups), layers_(std::move(layers)), fx_(fx) {}

SplatImage::~SplatImage() {
  std::lock_guard<std::mutex> lock(pool_mutex);
  pool.clear();
}

void SplatImage::add(const Splats& s) {
  if (s.records_.empty() && s.sums_.empty() && !s.grid_ && s.dropped_ == 0) return;
  if (s.summed_ && (s.width_ != width_ || s.height_ != height_ || s.groups_ != groups_ ||
                    s.layers_ != int(layers_.size()) || s.fx_ != fx_))
    throw RuntimeError("SplatImage::add: splats summed for another image layout");
  if (sums_.empty()) sums_.assign(size_t(width_) * size_t(height_) * stride(), 0);
  dropped_ += s.dropped_;
  s.for_each_sum([&](uint32_t pixel, uint32_t triple, const int64_t* v) {
    __int128* p = &sums_[size_t(pixel) * stride()];
    // The beauty is the sum of its split: every beauty splat is in exactly one category.
    if (triple < 3)
      for (int c = 0; c < 3; ++c) p[c] += v[c];
    for (int c = 0; c < 3; ++c) p[3 + 3 * size_t(triple) + size_t(c)] += v[c];
  });
  for (const Splats::Record& r : s.records()) {
    int64_t v[3];
    if (!quantize(r.L, v)) {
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
    if (r.flags & 4) {
      if (!fx_ || r.category > 3) {
        ++dropped_;
        continue;
      }
      add3(fx_offset() + 3 * size_t(r.category));
    }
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
      film::EffectSample fx;
      if (fx_) {
        const __int128* f = p + fx_offset();
        fx.direct_diffuse = to_color(f);
        fx.direct_specular = to_color(f + 3);
        fx.indirect_diffuse = to_color(f + 6);
        fx.indirect_specular = to_color(f + 9);
        s.fx = &fx;
      }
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
