#include "film/film.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <set>

#include "core/check.h"
#include "core/error.h"
#include "core/file.h"
#include "film/effect_frame.h"
#include "film/film_internal.h"

namespace nytr::film {

// ---------------------------------------------------------------------------------------------
// IdList

void Film::IdList::add(uint32_t id, uint32_t count) {
  IdEntry* d = mutable_data();
  uint32_t i = 0;
  while (i < size_ && d[i].id < id) ++i;
  if (i < size_ && d[i].id == id) {
    NYTR_CHECK_MSG(d[i].count <= std::numeric_limits<uint32_t>::max() - count,
                   "film: more than 2^32-1 samples of one id in a pixel");
    d[i].count += count;
    return;
  }
  if (size_ == capacity_) {
    uint32_t cap = capacity_ * 2;
    auto* grown = new IdEntry[cap];
    std::copy(d, d + size_, grown);
    if (capacity_ > kInline) delete[] heap_;
    heap_ = grown;
    capacity_ = cap;
    d = grown;
  }
  std::copy_backward(d + i, d + size_, d + size_ + 1);
  d[i] = IdEntry{id, count};
  ++size_;
}

void Film::IdList::assign(const IdList& o) {
  size_ = o.size_;
  if (o.size_ <= kInline) {
    capacity_ = kInline;
    std::copy(o.begin(), o.end(), inline_);
  } else {
    capacity_ = o.size_;
    heap_ = new IdEntry[capacity_];
    std::copy(o.begin(), o.end(), heap_);
  }
}

void Film::IdList::steal(IdList& o) noexcept {
  size_ = o.size_;
  capacity_ = o.capacity_;
  if (o.capacity_ > kInline)
    heap_ = o.heap_;
  else
    std::copy(o.inline_, o.inline_ + kInline, inline_);
  o.size_ = 0;
  o.capacity_ = kInline;
}

void Film::IdList::release() noexcept {
  if (capacity_ > kInline) delete[] heap_;
  size_ = 0;
  capacity_ = kInline;
}

// ---------------------------------------------------------------------------------------------
// Layout and storage

namespace {

constexpr int kMaxSize = 65536;

// Empty string when valid, otherwise what is wrong.
std::string layout_problem(const FilmLayout& layout) {
  if (layout.width <= 0 || layout.height <= 0 || layout.width > kMaxSize || layout.height > kMaxSize)
    return "film size " + std::to_string(layout.width) + "x" + std::to_string(layout.height) + " is not within 1.." +
           std::to_string(kMaxSize);
  std::set<std::string> seen;
  for (const auto& g : layout.light_groups) {
    if (g.empty()) return "empty light-group name";
    if (g.find('.') != std::string::npos) return "light-group name '" + g + "' contains '.'";
    if (!seen.insert(g).second) return "light group '" + g + "' appears twice";
  }
  return {};
}

}  // namespace

Film::Film(const FilmLayout& layout) : Film(layout, PixelRect{0, 0, layout.width, layout.height}) {}

Film::Film(const FilmLayout& layout, const PixelRect& rect) : layout_(layout), rect_(rect) {
  static_assert(sizeof(IdList) == 24, "coverage lists are per pixel: keep them small");
  if (std::string p = layout_problem(layout_); !p.empty()) throw UsageError("film: " + p);
  NYTR_CHECK_MSG(rect_.width() > 0 && rect_.height() > 0 && rect_.x0 >= 0 && rect_.y0 >= 0 &&
                     rect_.x1 <= layout_.width && rect_.y1 <= layout_.height,
                 "film: rectangle empty or outside the image");
  stride_ = slot::fx_base(layout_) + (layout_.effect_channels ? 3 * slot::fx_count : 0);
  size_t n = size_t(rect_.width()) * size_t(rect_.height());
  sums_.assign(n * stride_, 0.0);
  counts_.assign(n * 2, 0);
  objects_.resize(n);
  materials_.resize(n);
}

Film::Film(const Film& other) = default;
Film::Film(Film&&) noexcept = default;
Film& Film::operator=(const Film& other) = default;
Film& Film::operator=(Film&&) noexcept = default;
Film::~Film() = default;

size_t Film::index(int x, int y) const {
  NYTR_CHECK(rect_.contains(x, y));
  return size_t(y - rect_.y0) * size_t(rect_.width()) + size_t(x - rect_.x0);
}

const double* Film::sums(int x, int y) const { return &sums_[index(x, y) * stride_]; }

// ---------------------------------------------------------------------------------------------
// Accumulation

namespace {
inline void add3(double* d, const Vec3& v) {
  d[0] += double(v.x);
  d[1] += double(v.y);
  d[2] += double(v.z);
}
// Light: a NaN, an infinity or a negative value (a hostile texture through multiply, screen of
// huge values) adds nothing, so every light channel stays finite and >= 0 (issue 16, class 11).
inline double light(float v) { return std::isfinite(v) && v > 0.f ? double(v) : 0.0; }
inline void add_light3(double* d, const Vec3& v) {
  d[0] += light(v.x);
  d[1] += light(v.y);
  d[2] += light(v.z);
}
}  // namespace

void Film::add_sample(int x, int y, const SampleRecord& s) {
  size_t i = index(x, y);
  double* d = &sums_[i * stride_];
  add_light3(d + slot::L, s.L);
  d[slot::alpha] += double(s.alpha);
  add_light3(d + slot::emission, s.emission);
  add_light3(d + slot::direct, s.direct);
  add_light3(d + slot::indirect, s.indirect);
  if (s.light_groups) {
    for (size_t g = 0; g < layout_.light_groups.size(); ++g)
      add_light3(d + slot::light_groups + 3 * g, s.light_groups[g]);
  }
  if (layout_.effect_channels && s.fx) {
    double* f = d + slot::fx_base(layout_);
    add_light3(f, s.fx->direct_diffuse);
    add_light3(f + 3, s.fx->direct_specular);
    add_light3(f + 6, s.fx->indirect_diffuse);
    add_light3(f + 9, s.fx->indirect_specular);
    add_light3(f + 12, s.fx->unshadowed);
    if (s.hit) add3(f + 15, s.fx->diffuse_albedo);
  }
  counts_[2 * i] += 1;
  if (s.hit) {
    counts_[2 * i + 1] += 1;
    d[slot::depth] += double(s.depth);
    add3(d + slot::P, s.P);
    add3(d + slot::N, s.N);
    add3(d + slot::albedo, s.albedo);
    objects_[i].add(s.object_id, 1);
    materials_[i].add(s.material_id, 1);
  }
}

void Film::set_extra_layers(std::vector<std::string> names, std::vector<Color> pixels) {
  NYTR_CHECK_MSG(pixels.size() == names.size() * size_t(rect_.width()) * size_t(rect_.height()),
                 "film: extra layers do not match the film's pixels");
  extra_names_ = std::move(names);
  extra_pixels_ = std::move(pixels);
}

void Film::add_radiance(int x, int y, const SampleRecord& s) {
  double* d = &sums_[index(x, y) * stride_];
  add3(d + slot::L, s.L);
  add3(d + slot::emission, s.emission);
  add3(d + slot::direct, s.direct);
  add3(d + slot::indirect, s.indirect);
  if (s.light_groups) {
    for (size_t g = 0; g < layout_.light_groups.size(); ++g) add3(d + slot::light_groups + 3 * g, s.light_groups[g]);
  }
  // The light breakdown's radiance parts (a splat has no unshadowed light or albedo of its own).
  if (layout_.effect_channels && s.fx) {
    double* f = d + slot::fx_base(layout_);
    add3(f, s.fx->direct_diffuse);
    add3(f + 3, s.fx->direct_specular);
    add3(f + 6, s.fx->indirect_diffuse);
    add3(f + 9, s.fx->indirect_specular);
  }
}

// ---------------------------------------------------------------------------------------------
// Tiles

Film Film::tile(int x0, int y0, int x1, int y1) const {
  PixelRect r{x0, y0, x1, y1};
  NYTR_CHECK_MSG(
      r.width() > 0 && r.height() > 0 && x0 >= rect_.x0 && y0 >= rect_.y0 && x1 <= rect_.x1 && y1 <= rect_.y1,
      "film: tile rectangle empty or outside the film");
  return Film(layout_, r);
}

void Film::merge_tile(const Film& t) {
  if (t.layout_.width != layout_.width || t.layout_.height != layout_.height ||
      t.layout_.light_groups != layout_.light_groups || t.layout_.effect_channels != layout_.effect_channels)
    throw RuntimeError("film: cannot merge a tile of a different film layout (" + std::to_string(t.layout_.width) +
                       "x" + std::to_string(t.layout_.height) + ", " + std::to_string(t.layout_.light_groups.size()) +
                       " light groups)");
  const PixelRect& r = t.rect_;
  if (r.x0 < rect_.x0 || r.y0 < rect_.y0 || r.x1 > rect_.x1 || r.y1 > rect_.y1)
    throw RuntimeError("film: tile [" + std::to_string(r.x0) + "," + std::to_string(r.x1) + ")x[" +
                       std::to_string(r.y0) + "," + std::to_string(r.y1) + ") lies outside the film");
  for (int y = r.y0; y < r.y1; ++y) {
    for (int x = r.x0; x < r.x1; ++x) {
      size_t i = index(x, y), j = t.index(x, y);
      double* d = &sums_[i * stride_];
      const double* s = &t.sums_[j * stride_];
      for (size_t k = 0; k < stride_; ++k) d[k] += s[k];
      counts_[2 * i] += t.counts_[2 * j];
      counts_[2 * i + 1] += t.counts_[2 * j + 1];
      for (const IdEntry& e : t.objects_[j]) objects_[i].add(e.id, e.count);
      for (const IdEntry& e : t.materials_[j]) materials_[i].add(e.id, e.count);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Serialization: little-endian (static_assert below), checksummed.
//
//   "NYTRFILM" u32 version  i32 width height x0 y0 x1 y1  u32 groups {u32 length, bytes}...
//   f64 sums[pixels * stride]  u64 counts[pixels * 2]
//   objects then materials: per pixel u32 n, n x (u32 id, u32 count), ids increasing
//   u64 xxHash64 of everything before it

namespace {

static_assert(std::endian::native == std::endian::little, "film serialization assumes a little-endian host");

constexpr char kMagic[8] = {'N', 'Y', 'T', 'R', 'F', 'I', 'L', 'M'};
constexpr uint32_t kVersion = 2;  // 2: the effect-channels flag
constexpr uint32_t kMaxLightGroups = 4096;
constexpr uint32_t kMaxNameLength = 4096;
const char* const kDataName = "film data";

class Writer {
 public:
  std::vector<uint8_t> bytes;
  template <class T>
  void put(const T& v) {
    const auto* p = reinterpret_cast<const uint8_t*>(&v);
    bytes.insert(bytes.end(), p, p + sizeof(T));
  }
  void put_bytes(const void* data, size_t n) {
    const auto* p = static_cast<const uint8_t*>(data);
    bytes.insert(bytes.end(), p, p + n);
  }
};

class Reader {
 public:
  Reader(const uint8_t* data, size_t size) : data_(data), size_(size) {}
  [[noreturn]] void fail(const std::string& message) const {
    throw InputError(kDataName, "byte " + std::to_string(pos_), message);
  }
  void need(size_t n, const char* what) const {
    if (n > size_ - pos_)
      fail(std::string("truncated: ") + what + " needs " + std::to_string(n) + " bytes, " +
           std::to_string(size_ - pos_) + " left");
  }
  template <class T>
  T get(const char* what) {
    need(sizeof(T), what);
    T v;
    std::memcpy(&v, data_ + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  void get_bytes(void* out, size_t n, const char* what) {
    need(n, what);
    if (n) std::memcpy(out, data_ + pos_, n);
    pos_ += n;
  }
  size_t pos() const { return pos_; }
  size_t left() const { return size_ - pos_; }

 private:
  const uint8_t* data_;
  size_t size_, pos_ = 0;
};

}  // namespace

std::vector<uint8_t> Film::serialize() const {
  Writer w;
  w.put_bytes(kMagic, sizeof kMagic);
  w.put(kVersion);
  for (int v : {layout_.width, layout_.height, rect_.x0, rect_.y0, rect_.x1, rect_.y1}) w.put(int32_t(v));
  w.put(uint32_t(layout_.light_groups.size()));
  for (const auto& g : layout_.light_groups) {
    w.put(uint32_t(g.size()));
    w.put_bytes(g.data(), g.size());
  }
  w.put(uint32_t(layout_.effect_channels ? 1 : 0));
  w.put_bytes(sums_.data(), sums_.size() * sizeof(double));
  w.put_bytes(counts_.data(), counts_.size() * sizeof(uint64_t));
  for (const auto* lists : {&objects_, &materials_}) {
    for (const IdList& l : *lists) {
      w.put(l.size());
      for (const IdEntry& e : l) {
        w.put(e.id);
        w.put(e.count);
      }
    }
  }
  w.put(hash_bytes(w.bytes.data(), w.bytes.size()));
  return std::move(w.bytes);
}

Film Film::deserialize(const uint8_t* data, size_t size) {
  if (size < sizeof kMagic + 8 || std::memcmp(data, kMagic, sizeof kMagic) != 0)
    throw InputError(kDataName, "byte 0", "not nytr film data (bad magic number)");
  uint64_t stored;
  std::memcpy(&stored, data + size - 8, 8);
  if (stored != hash_bytes(data, size - 8))
    throw InputError(kDataName, "byte " + std::to_string(size - 8), "checksum mismatch (corrupt or truncated data)");

  Reader r(data, size - 8);
  char magic[8];
  r.get_bytes(magic, 8, "magic");
  uint32_t version = r.get<uint32_t>("version");
  if (version != kVersion)
    r.fail("unsupported film data version " + std::to_string(version) + " (expected " + std::to_string(kVersion) + ")");
  int32_t v[6];
  for (auto& x : v) x = r.get<int32_t>("header");
  FilmLayout layout;
  layout.width = v[0];
  layout.height = v[1];
  PixelRect rect{v[2], v[3], v[4], v[5]};
  uint32_t groups = r.get<uint32_t>("light-group count");
  if (groups > kMaxLightGroups) r.fail("implausible light-group count " + std::to_string(groups));
  for (uint32_t g = 0; g < groups; ++g) {
    uint32_t n = r.get<uint32_t>("light-group name length");
    if (n > kMaxNameLength) r.fail("implausible light-group name length " + std::to_string(n));
    std::string name(n, '\0');
    r.get_bytes(name.data(), n, "light-group name");
    layout.light_groups.push_back(std::move(name));
  }
  uint32_t fx = r.get<uint32_t>("effect-channels flag");
  if (fx > 1) r.fail("bad effect-channels flag " + std::to_string(fx));
  layout.effect_channels = fx == 1;
  if (std::string p = layout_problem(layout); !p.empty()) r.fail(p);
  if (rect.width() <= 0 || rect.height() <= 0 || rect.x0 < 0 || rect.y0 < 0 || rect.x1 > layout.width ||
      rect.y1 > layout.height)
    r.fail("tile rectangle is empty or outside the image");

  Film film(layout, rect);
  size_t pixels = size_t(rect.width()) * size_t(rect.height());
  // Sizes are bounded by kMaxSize and kMaxLightGroups, so these products cannot overflow size_t.
  size_t sum_bytes = film.sums_.size() * sizeof(double), count_bytes = film.counts_.size() * sizeof(uint64_t);
  r.need(sum_bytes, "pixel sums");
  r.get_bytes(film.sums_.data(), sum_bytes, "pixel sums");
  r.need(count_bytes, "sample counts");
  size_t counts_at = r.pos();
  r.get_bytes(film.counts_.data(), count_bytes, "sample counts");
  for (size_t i = 0; i < pixels; ++i) {
    if (film.counts_[2 * i + 1] > film.counts_[2 * i])
      throw InputError(kDataName, "byte " + std::to_string(counts_at + 16 * i),
                       "pixel " + std::to_string(i) + " has more hits than samples");
  }
  for (auto* lists : {&film.objects_, &film.materials_}) {
    for (size_t i = 0; i < pixels; ++i) {
      uint32_t n = r.get<uint32_t>("coverage list length");
      if (n > r.left() / 8) r.fail("coverage list of " + std::to_string(n) + " entries runs past the end");
      uint64_t total = 0;
      int64_t last = -1;
      for (uint32_t k = 0; k < n; ++k) {
        uint32_t id = r.get<uint32_t>("id"), count = r.get<uint32_t>("id count");
        if (int64_t(id) <= last) r.fail("coverage list ids not increasing");
        if (count == 0) r.fail("coverage entry with no samples");
        last = id;
        total += count;
        (*lists)[i].add(id, count);
      }
      if (total > film.counts_[2 * i + 1]) r.fail("coverage list counts more samples than hit the pixel");
    }
  }
  if (r.left() != 0) r.fail(std::to_string(r.left()) + " unexpected bytes after the film data");
  return film;
}

// ---------------------------------------------------------------------------------------------
// Resolved values

namespace {
inline Color mean3(const double* d, uint64_t n) {
  if (n == 0) return Color(0.f);
  double inv = 1.0 / double(n);
  return Color(float(d[0] * inv), float(d[1] * inv), float(d[2] * inv));
}
}  // namespace

Color Film::beauty(int x, int y) const { return mean3(sums(x, y) + slot::L, sample_count(x, y)); }

float Film::alpha(int x, int y) const {
  uint64_t n = sample_count(x, y);
  return n ? float(sums(x, y)[slot::alpha] / double(n)) : 0.f;
}

float Film::depth(int x, int y) const {
  uint64_t n = hit_count(x, y);
  return n ? float(sums(x, y)[slot::depth] / double(n)) : kInfinity;
}

uint64_t Film::sample_count(int x, int y) const { return counts_[2 * index(x, y)]; }
uint64_t Film::hit_count(int x, int y) const { return counts_[2 * index(x, y) + 1]; }

Color Film::channel(std::string_view name, int x, int y) const {
  const double* d = sums(x, y);
  uint64_t n = sample_count(x, y), hits = hit_count(x, y);
  if (name == "beauty") return mean3(d + slot::L, n);
  if (name == "alpha") return Color(alpha(x, y));
  if (name == "emission") return mean3(d + slot::emission, n);
  if (name == "direct") return mean3(d + slot::direct, n);
  if (name == "indirect") return mean3(d + slot::indirect, n);
  if (name == "albedo") return mean3(d + slot::albedo, hits);
  if (name == "P") return mean3(d + slot::P, hits);
  if (name == "N") return mean3(d + slot::N, hits);
  if (name == "depth") return Color(depth(x, y));
  if (name.starts_with("light.")) {
    std::string_view group = name.substr(6);
    for (size_t g = 0; g < layout_.light_groups.size(); ++g)
      if (layout_.light_groups[g] == group) return mean3(d + slot::light_groups + 3 * g, n);
  }
  if (layout_.effect_channels)
    for (size_t k = 0; k < slot::fx_count; ++k)
      if (name == slot::fx_names[k])
        return mean3(d + slot::fx_base(layout_) + 3 * k, k + 1 == slot::fx_count ? hits : n);
  std::string valid = "beauty, alpha, emission, direct, indirect, albedo, P, N, depth";
  for (const auto& g : layout_.light_groups) valid += ", light." + g;
  if (layout_.effect_channels)
    for (const char* f : slot::fx_names) valid += std::string(", ") + f;
  throw UsageError("film: no channel '" + std::string(name) + "' (valid: " + valid + ")");
}

namespace {

std::vector<Film::Coverage> rank_coverage(const IdEntry* begin, const IdEntry* end, uint64_t samples) {
  std::vector<IdEntry> e(begin, end);
  // Stable on the id order of the list, so equal counts keep the smaller id first.
  std::stable_sort(e.begin(), e.end(), [](const IdEntry& a, const IdEntry& b) { return a.count > b.count; });
  std::vector<Film::Coverage> out;
  out.reserve(e.size());
  for (const IdEntry& x : e) out.push_back({x.id, float(double(x.count) / double(samples))});
  return out;
}

}  // namespace

uint32_t majority_id(const IdEntry* begin, const IdEntry* end, uint64_t samples, uint64_t hits) {
  uint32_t best = kBackgroundId;
  uint64_t best_count = samples - hits;  // escaped samples vote for the background
  // Entries are sorted by id, so on equal counts the smaller id, seen first, stays; an object
  // beats the background on a tie.
  for (const IdEntry* e = begin; e != end; ++e) {
    if (e->count > best_count || (e->count == best_count && best == kBackgroundId)) {
      best = e->id;
      best_count = e->count;
    }
  }
  return hits ? best : kBackgroundId;
}

std::vector<Film::Coverage> Film::object_coverage(int x, int y) const {
  const IdList& l = objects_[index(x, y)];
  return rank_coverage(l.begin(), l.end(), sample_count(x, y));
}

std::vector<Film::Coverage> Film::material_coverage(int x, int y) const {
  const IdList& l = materials_[index(x, y)];
  return rank_coverage(l.begin(), l.end(), sample_count(x, y));
}

uint32_t Film::object_id(int x, int y) const {
  const IdList& l = objects_[index(x, y)];
  return majority_id(l.begin(), l.end(), sample_count(x, y), hit_count(x, y));
}

uint32_t Film::material_id(int x, int y) const {
  const IdList& l = materials_[index(x, y)];
  return majority_id(l.begin(), l.end(), sample_count(x, y), hit_count(x, y));
}

EffectFrame Film::effect_frame() const {
  NYTR_CHECK_MSG(layout_.effect_channels, "film: effect_frame() needs a layout with effect_channels");
  EffectFrame f;
  f.width = rect_.width();
  f.height = rect_.height();
  f.has_breakdown = true;
  f.light_groups = layout_.light_groups;
  const size_t G = layout_.light_groups.size();
  f.pixels.resize(size_t(f.width) * size_t(f.height));
  f.groups.resize(f.pixels.size() * G * 3);
  const size_t fx = slot::fx_base(layout_);
  for (int y = rect_.y0; y < rect_.y1; ++y)
    for (int x = rect_.x0; x < rect_.x1; ++x) {
      const size_t i = index(x, y);  // rect-relative, row-major: the frame's pixel index too
      const double* d = &sums_[i * stride_];
      const uint64_t n = counts_[2 * i], hits = counts_[2 * i + 1];
      // The means exactly as write_exr forms them: sum times the reciprocal count.
      const double inv_n = n ? 1.0 / double(n) : 0.0, inv_h = hits ? 1.0 / double(hits) : 0.0;
      EffectPixel& p = f.pixels[i];
      for (int k = 0; k < 3; ++k) {
        p.rgb[k] = float(d[slot::L + k] * inv_n);
        p.P[k] = float(d[slot::P + k] * inv_h);
        p.N[k] = float_to_half(float(d[slot::N + k] * inv_h));
        p.emission[k] = float_to_half(float(d[slot::emission + k] * inv_n));
        for (size_t l = 0; l < slot::fx_count; ++l)
          p.fx[l][k] = float_to_half(float(d[fx + 3 * l + k] * (l + 1 == slot::fx_count ? inv_h : inv_n)));
        for (size_t g = 0; g < G; ++g)
          f.groups[(i * G + g) * 3 + size_t(k)] =
              float_to_half(float(d[slot::light_groups + 3 * g + size_t(k)] * inv_n));
      }
      p.alpha = float(d[slot::alpha] * inv_n);
      p.depth = hits ? float(d[slot::depth] * inv_h) : kInfinity;
      p.object_id = majority_id(objects_[i].begin(), objects_[i].end(), n, hits);
      p.material_id = majority_id(materials_[i].begin(), materials_[i].end(), n, hits);
    }
  return f;
}

}  // namespace nytr::film
