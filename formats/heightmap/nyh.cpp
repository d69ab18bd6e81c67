#include "heightmap/nyh.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <functional>
#include <limits>
#include <new>
#include <nlohmann/json.hpp>

#include "common/binary.h"
#include "core/error.h"
#include "core/file.h"
#include "core/json.h"
#include "core/mapped_file.h"
#include "core/tool.h"

static_assert(std::endian::native == std::endian::little,
              ".nyh is little-endian and the reader hands out its arrays in place");

namespace nytr::heightmap {

using formats::find_bad_utf8;
using formats::is_hex16;
using formats::load_f64;
using formats::load_u32;
using formats::load_u64;
using formats::put_u32;

// The file's bytes: mapped, or an aligned copy (core/mapped_file.h).
struct HeightmapFile::Storage {
  explicit Storage(MappedFile f) : file(std::move(f)), data(file.data()), size(file.size()) {}
  MappedFile file;
  const uint8_t* data;
  size_t size;
};

namespace {

constexpr uint8_t kMagic[8] = {0x89, 'N', 'Y', 'H', '\r', '\n', 0x1a, '\n'};
constexpr uint64_t kHeaderSize = 64;
constexpr uint64_t kEntrySize = 32;
constexpr uint64_t kAlignment = 64;
constexpr uint32_t kFlagPixelIsPoint = 1, kFlagHasNodata = 2, kFlagGeographic = 4;
constexpr uint32_t kKnownFlags = 7;

enum SectionId : uint32_t { kHeights = 1, kNodata = 2, kPyramid = 3, kGeoref = 4, kCrs = 5, kProvenance = 6 };
constexpr uint32_t kLastKnownId = 6;
enum ElementType : uint32_t { kFloat32 = 1, kUint32 = 2, kStringTable = 3, kUint8 = 4, kFloat64 = 5 };
constexpr uint32_t kGeorefCount = 9;

struct SectionRule {
  const char* name;
  uint32_t type, components, element_size;
};
constexpr SectionRule kRules[kLastKnownId + 1] = {
    {"unknown", 0, 0, 0},
    {"heights", kFloat32, 1, 4},
    {"nodata", kUint8, 1, 1},
    {"pyramid", kFloat32, 2, 4},
    {"georeference", kFloat64, 1, 8},
    {"crs", kStringTable, 1, 0},
    {"provenance", kStringTable, 1, 0},
};
const char* section_name(uint32_t id) { return id <= kLastKnownId ? kRules[id].name : "unknown"; }

std::string num(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.9g", x);
  return buf;
}

// The shared byte checks (common/binary.h) with this format's section names.
struct Validator : formats::ByteValidator {
  std::vector<std::string> strings(const SectionInfo& s) const {
    return ByteValidator::strings(s.offset, s.size, s.count, section_name(s.id));
  }
};

// Min and max of the valid samples in [x0, x1] x [y0, y1] (inclusive): the level-1 pyramid nodes.
void sample_range(const float* h, const uint8_t* mask, uint32_t w, uint32_t x0, uint32_t x1, uint32_t y0, uint32_t y1,
                  float& lo, float& hi) {
  lo = kEmptyMin;
  hi = kEmptyMax;
  for (uint32_t y = y0; y <= y1; ++y)
    for (uint32_t x = x0; x <= x1; ++x) {
      uint64_t i = uint64_t(y) * w + x;
      if (is_nodata(mask, i)) continue;
      lo = std::min(lo, h[i]);
      hi = std::max(hi, h[i]);
    }
}

// Calls `node(level_index, i, j, lo, hi)` for every pyramid node, level 1 from the samples and each
// further level from the one below it (read back through `read`).
void for_each_node(uint32_t w, uint32_t h, const float* heights, const uint8_t* mask,
                   const std::vector<PyramidLevel>& levels, const std::function<const float*(uint64_t)>& read,
                   const std::function<void(size_t, uint32_t, uint32_t, float, float)>& node) {
  for (size_t k = 0; k < levels.size(); ++k) {
    const PyramidLevel& L = levels[k];
    for (uint32_t j = 0; j < L.ny; ++j)
      for (uint32_t i = 0; i < L.nx; ++i) {
        float lo, hi;
        if (k == 0) {
          sample_range(heights, mask, w, 2 * i, std::min(2 * i + 2, w - 1), 2 * j, std::min(2 * j + 2, h - 1), lo, hi);
        } else {
          const PyramidLevel& C = levels[k - 1];
          lo = kEmptyMin;
          hi = kEmptyMax;
          for (uint32_t cj = 2 * j; cj < std::min(2 * j + 2, C.ny); ++cj)
            for (uint32_t ci = 2 * i; ci < std::min(2 * i + 2, C.nx); ++ci) {
              const float* c = read(C.offset + uint64_t(cj) * C.nx + ci);
              lo = std::min(lo, c[0]);
              hi = std::max(hi, c[1]);
            }
        }
        node(k, i, j, lo, hi);
      }
  }
}

}  // namespace

std::vector<PyramidLevel> pyramid_layout(uint32_t width, uint32_t height) {
  std::vector<PyramidLevel> levels;
  if (width < 2 || height < 2) return levels;
  uint64_t offset = 0;
  uint32_t cw = width - 1, ch = height - 1;
  for (uint32_t k = 1;; ++k) {
    PyramidLevel L;
    L.nx = uint32_t((uint64_t(cw) + (uint64_t(1) << k) - 1) >> k);
    L.ny = uint32_t((uint64_t(ch) + (uint64_t(1) << k) - 1) >> k);
    L.offset = offset;
    offset += uint64_t(L.nx) * L.ny;
    levels.push_back(L);
    if (L.nx == 1 && L.ny == 1) break;
  }
  return levels;
}

uint64_t pyramid_node_count(uint32_t width, uint32_t height) {
  auto levels = pyramid_layout(width, height);
  return levels.empty() ? 0 : levels.back().offset + 1;
}

HeightmapFile::HeightmapFile(HeightmapFile&&) noexcept = default;
HeightmapFile& HeightmapFile::operator=(HeightmapFile&&) noexcept = default;
HeightmapFile::~HeightmapFile() = default;

HeightmapFile HeightmapFile::open(const std::string& path) {
  HeightmapFile f;
  f.storage_ = std::make_unique<Storage>(MappedFile::map(path));
  f.path_ = path;
  f.validate();
  return f;
}

HeightmapFile HeightmapFile::from_memory(const void* data, size_t size, const std::string& name) {
  HeightmapFile f;
  f.storage_ = std::make_unique<Storage>(MappedFile::copy(data, size));
  f.path_ = name;
  f.validate();
  return f;
}

void HeightmapFile::validate() {
  const uint8_t* b = storage_->data;
  const uint64_t n = storage_->size;
  Validator v{{path_, b}};

  // 1. Header.
  for (size_t i = 0; i < sizeof kMagic; ++i)
    if (i >= n || b[i] != kMagic[i])
      v.fail(i, nullptr,
             i >= n ? "file ends inside the magic number: not a .nyh file" : "bad magic number: not a .nyh file");
  if (n < kHeaderSize) v.fail(n, nullptr, "file ends inside the 64-byte header (truncated)");
  version_ = load_u32(b + 8);
  if (version_ != kFormatVersion)
    v.fail(8, nullptr,
           "unsupported version " + std::to_string(version_) + " (this reader knows version " +
               std::to_string(kFormatVersion) + ")");
  if (load_u32(b + 12) != kHeaderSize) v.fail(12, nullptr, "header size must be 64");
  file_size_ = load_u64(b + 16);
  if (file_size_ != n)
    v.fail(16, nullptr,
           "header says the file has " + std::to_string(file_size_) + " bytes but it has " + std::to_string(n) +
               (n < file_size_ ? " (truncated)" : ""));
  width_ = load_u32(b + 24);
  height_ = load_u32(b + 28);
  if (width_ < 2 || width_ > kMaxSide) v.fail(24, nullptr, "width " + std::to_string(width_) + " outside [2, 2^20]");
  if (height_ < 2 || height_ > kMaxSide)
    v.fail(28, nullptr, "height " + std::to_string(height_) + " outside [2, 2^20]");
  const uint64_t samples = uint64_t(width_) * height_;
  if (samples > kMaxSamples) v.fail(24, nullptr, std::to_string(samples) + " samples: more than 2^31");
  uint32_t section_count = load_u32(b + 32);
  if (load_u32(b + 36) != kEntrySize) v.fail(36, nullptr, "section entry size must be 32");
  if (load_u64(b + 40) != kHeaderSize) v.fail(40, nullptr, "section table must start at byte 64");
  tile_level_ = load_u32(b + 48);
  if (tile_level_ < 1 || tile_level_ > kMaxTileLevel)
    v.fail(48, nullptr, "tile level " + std::to_string(tile_level_) + " outside [1, 12]");
  uint32_t flags = load_u32(b + 52);
  if (flags & ~kKnownFlags) v.fail(52, nullptr, "unknown flag bits set");
  for (uint64_t i = 56; i < kHeaderSize; ++i)
    if (b[i] != 0) v.fail(i, nullptr, "reserved header byte is not zero");
  if (section_count > (n - kHeaderSize) / kEntrySize)
    v.fail(32, nullptr, std::to_string(section_count) + " section table entries do not fit in the file");
  const uint64_t table_end = kHeaderSize + uint64_t(section_count) * kEntrySize;
  levels_ = pyramid_layout(width_, height_);
  const uint64_t nodes = levels_.back().offset + 1;

  // 2. Section table.
  const SectionInfo* found[kLastKnownId + 1] = {};
  sections_.clear();
  sections_.reserve(section_count);
  struct Extent {
    uint64_t begin, end;
    size_t entry;
  };
  std::vector<Extent> extents;
  for (uint32_t i = 0; i < section_count; ++i) {
    const uint64_t at = kHeaderSize + uint64_t(i) * kEntrySize;
    const uint8_t* e = b + at;
    SectionInfo s;
    s.id = load_u32(e);
    s.element_type = load_u32(e + 4);
    s.components = load_u32(e + 8);
    s.count = load_u32(e + 12);
    s.offset = load_u64(e + 16);
    s.size = load_u64(e + 24);
    s.name = section_name(s.id);
    const char* sec = s.name.c_str();
    if (s.offset % kAlignment != 0)
      v.fail(at + 16, sec, "offset " + std::to_string(s.offset) + " is not 64-byte aligned");
    if (s.offset > n || s.size > n - s.offset)
      v.fail(at + 24, sec,
             "section [" + std::to_string(s.offset) + ", +" + std::to_string(s.size) + ") runs past the end of the " +
                 std::to_string(n) + "-byte file");
    if (s.id >= 1 && s.id <= kLastKnownId) {
      const SectionRule& r = kRules[s.id];
      if (found[s.id]) v.fail(at, sec, "section appears twice in the table");
      if (s.element_type != r.type)
        v.fail(at + 4, sec, "element type " + std::to_string(s.element_type) + ", expected " + std::to_string(r.type));
      if (s.components != r.components)
        v.fail(at + 8, sec, std::to_string(s.components) + " components, expected " + std::to_string(r.components));
      uint64_t expected = s.count;
      switch (s.id) {
        case kHeights:
          expected = samples;
          break;
        case kNodata:
          expected = mask_bytes(samples);
          break;
        case kPyramid:
          expected = nodes;
          break;
        case kGeoref:
          expected = kGeorefCount;
          break;
        case kCrs:
          expected = 1;
          break;
        case kProvenance:
          expected = 4;
          break;
      }
      if (s.count != expected)
        v.fail(at + 12, sec, "count " + std::to_string(s.count) + ", expected " + std::to_string(expected));
      if (r.type != kStringTable && s.size != uint64_t(s.count) * r.components * r.element_size)
        v.fail(at + 24, sec,
               "size " + std::to_string(s.size) + ", expected " +
                   std::to_string(uint64_t(s.count) * r.components * r.element_size));
      if (r.type == kStringTable && uint64_t(s.count) * 4 > s.size)
        v.fail(at + 12, sec, std::to_string(s.count) + " strings cannot fit in " + std::to_string(s.size) + " bytes");
    }
    sections_.push_back(s);
    if (s.id >= 1 && s.id <= kLastKnownId) found[s.id] = &sections_.back();
    if (s.size > 0) extents.push_back({s.offset, s.offset + s.size, i});
  }
  std::sort(extents.begin(), extents.end(), [](const Extent& a, const Extent& c) { return a.begin < c.begin; });
  uint64_t prev_end = table_end;
  const char* prev_name = "section table";
  for (const Extent& x : extents) {
    const char* sec = sections_[x.entry].name.c_str();
    if (x.begin < prev_end)
      v.fail(
          x.begin, sec,
          std::string("section overlaps the ") + prev_name + " (which ends at byte " + std::to_string(prev_end) + ")");
    prev_end = x.end;
    prev_name = sec;
  }
  for (uint32_t id : {kHeights, kPyramid, kGeoref, kCrs, kProvenance})
    if (!found[id]) v.fail(32, kRules[id].name, "required section is missing from the section table");
  const bool has_nodata = flags & kFlagHasNodata;
  if (has_nodata && !found[kNodata]) v.fail(52, "nodata", "the no-data flag is set but the section is missing");
  if (!has_nodata && found[kNodata])
    v.fail(52, "nodata", "a no-data section is present but the no-data flag is not set");

  // 3. Heights and mask.
  heights_ = reinterpret_cast<const float*>(b + found[kHeights]->offset);
  nodata_ = has_nodata ? b + found[kNodata]->offset : nullptr;
  if (nodata_ && (samples & 7)) {
    uint8_t last = nodata_[mask_bytes(samples) - 1];
    if (last >> (samples & 7))
      v.fail(found[kNodata]->offset + mask_bytes(samples) - 1, "nodata", "bits past the last sample are not zero");
  }
  valid_count_ = 0;
  for (uint64_t i = 0; i < samples; ++i) {
    if (!std::isfinite(heights_[i]))
      v.fail(found[kHeights]->offset + 4 * i, "heights",
             std::string(std::isnan(heights_[i]) ? "NaN" : "infinite") + " height at sample (" +
                 std::to_string(i % width_) + ", " + std::to_string(i / width_) + ")" +
                 (is_nodata(i) ? " (a no-data sample must still hold a finite value)" : ""));
    valid_count_ += !is_nodata(i);
  }
  if (valid_count_ == 0)
    v.fail(found[kNodata] ? found[kNodata]->offset : found[kHeights]->offset, "nodata", "every sample is no-data");

  // 4. Pyramid: recomputed level by level from the samples and the level below, compared exactly.
  pyramid_ = reinterpret_cast<const float*>(b + found[kPyramid]->offset);
  const uint64_t pyr_at = found[kPyramid]->offset;
  for_each_node(
      width_, height_, heights_, nodata_, levels_, [&](uint64_t node) { return pyramid_ + 2 * node; },
      [&](size_t k, uint32_t i, uint32_t j, float lo, float hi) {
        uint64_t node = levels_[k].offset + uint64_t(j) * levels_[k].nx + i;
        const float* p = pyramid_ + 2 * node;
        if (p[0] != lo || p[1] != hi)
          v.fail(pyr_at + 8 * node, "pyramid",
                 "level " + std::to_string(k + 1) + " node (" + std::to_string(i) + ", " + std::to_string(j) +
                     ") holds [" + num(p[0]) + ", " + num(p[1]) + "] but its samples span [" + num(lo) + ", " +
                     num(hi) + "]");
      });
  const float* root = pyramid_ + 2 * levels_.back().offset;
  height_min_ = root[0];
  height_max_ = root[1];

  // 5. Georeference.
  const uint64_t g_at = found[kGeoref]->offset;
  double g[kGeorefCount];
  for (uint32_t i = 0; i < kGeorefCount; ++i) {
    g[i] = load_f64(b + g_at + 8 * i);
    if (!std::isfinite(g[i])) v.fail(g_at + 8 * i, "georeference", "value " + std::to_string(i) + " is not finite");
  }
  const char* positive[] = {"spacing_x_m", "spacing_y_m", "exaggeration"};
  for (int i = 0; i < 3; ++i)
    if (!(g[i] > 0))
      v.fail(g_at + 8 * i, "georeference", std::string(positive[i]) + " " + num(g[i]) + " is not positive");
  if (!(g[5] > 0)) v.fail(g_at + 40, "georeference", "step_x " + num(g[5]) + " is not positive");
  if (!(g[6] > 0)) v.fail(g_at + 48, "georeference", "step_y " + num(g[6]) + " is not positive");
  if (float(g[7]) != height_min_ || float(g[8]) != height_max_)
    v.fail(g_at + 56, "georeference",
           "height range [" + num(g[7]) + ", " + num(g[8]) + "] differs from the samples' [" + num(height_min_) + ", " +
               num(height_max_) + "]");
  geo_.spacing_x_m = g[0];
  geo_.spacing_y_m = g[1];
  geo_.exaggeration = g[2];
  geo_.origin_x = g[3];
  geo_.origin_y = g[4];
  geo_.step_x = g[5];
  geo_.step_y = g[6];
  if (std::string problem = georeference_problem(geo_, height_min_, height_max_, width_, height_); !problem.empty())
    v.fail(g_at, "georeference", problem);
  geo_.pixel_is_point = flags & kFlagPixelIsPoint;
  geo_.geographic = flags & kFlagGeographic;
  geo_.crs_wkt = v.strings(*found[kCrs])[0];

  // 6. Provenance.
  std::vector<std::string> prov = v.strings(*found[kProvenance]);
  source_path_ = prov[0];
  source_hash_ = prov[1];
  settings_json_ = prov[2];
  tool_version_ = prov[3];
  if (!source_hash_.empty() && !is_hex16(source_hash_))
    v.fail(found[kProvenance]->offset, "provenance",
           "source hash '" + source_hash_ + "' is not 16 lower-case hex digits");
  nlohmann::json settings;
  try {
    settings = parse_json(settings_json_, "settings");  // nesting and number range limited
  } catch (const InputError&) {
    settings = nullptr;
  }
  if (!settings.is_object()) v.fail(found[kProvenance]->offset, "provenance", "build settings are not a JSON object");
}

std::string georeference_problem(const Georeference& g, double height_min, double height_max, uint32_t width,
                                 uint32_t height) {
  auto outside = [](const char* name, double v, double lo, double hi) -> std::string {
    if (std::isfinite(v) && v >= lo && v <= hi) return {};
    char buf[160];
    std::snprintf(buf, sizeof buf, "%s %.17g is outside [%g, %g]", name, v, lo, hi);
    return buf;
  };
  for (std::string p :
       {outside("spacing_x_m", g.spacing_x_m, kMinSpacing, kMaxSpacing),
        outside("spacing_y_m", g.spacing_y_m, kMinSpacing, kMaxSpacing),
        outside("exaggeration", g.exaggeration, kMinExaggeration, kMaxExaggeration),
        outside("lowest height", height_min, -kMaxAbsHeight, kMaxAbsHeight),
        outside("highest height", height_max, -kMaxAbsHeight, kMaxAbsHeight),
        outside("grid width x spacing_x_m", double(width) * g.spacing_x_m, 0, kMaxExtent),
        outside("grid height x spacing_y_m", double(height) * g.spacing_y_m, 0, kMaxExtent),
        outside("|height| x exaggeration", std::max(std::fabs(height_min), std::fabs(height_max)) * g.exaggeration, 0,
                kMaxExtent)})
    if (!p.empty()) return p + " (a .nyh keeps its values usable as float32 by the intersector)";
  if (!std::isfinite(g.origin_x) || !std::isfinite(g.origin_y) || !(g.step_x > 0) || !(g.step_y > 0) ||
      !std::isfinite(g.step_x) || !std::isfinite(g.step_y))
    return "origin and steps must be finite, the steps positive";
  return {};
}

namespace {

[[noreturn]] void bad_data(const std::string& message) {
  throw RuntimeError("write_heightmap: invalid heightmap data: " + message);
}

std::vector<uint8_t> string_table(const std::vector<std::string>& list) {
  for (const std::string& s : list)
    if (s.size() > std::numeric_limits<uint32_t>::max()) bad_data("string too long");
  return formats::encode_string_table(list);
}

// Emits the file as (offset, bytes, size) chunks in increasing offset order; the gaps are zero.
// Returns the file size.
using Emit = std::function<void(uint64_t offset, const void* data, uint64_t size)>;
uint64_t emit_heightmap(const HeightmapData& d, const Emit& emit) {
  if (d.width < 2 || d.height < 2 || d.width > kMaxSide || d.height > kMaxSide)
    bad_data("grid " + std::to_string(d.width) + " x " + std::to_string(d.height) + " outside [2, 2^20] per side");
  const uint64_t samples = uint64_t(d.width) * d.height;
  if (samples > kMaxSamples) bad_data("more than 2^31 samples");
  if (d.heights.size() != samples) bad_data("heights are not width x height");
  if (!d.nodata.empty() && d.nodata.size() != mask_bytes(samples)) bad_data("no-data mask has the wrong size");
  if (d.tile_level < 1 || d.tile_level > kMaxTileLevel) bad_data("tile level outside [1, 12]");
  const uint8_t* mask = d.nodata.empty() ? nullptr : d.nodata.data();

  // Heights with no-data samples set to the lowest valid height (finite, harmless for min/max).
  float lowest = kEmptyMin;
  uint64_t valid = 0;
  for (uint64_t i = 0; i < samples; ++i)
    if (!is_nodata(mask, i)) {
      if (!std::isfinite(d.heights[i])) bad_data("non-finite height at a valid sample " + std::to_string(i));
      lowest = std::min(lowest, d.heights[i]);
      ++valid;
    }
  if (valid == 0) bad_data("every sample is no-data");
  const std::vector<float>* heights = &d.heights;
  std::vector<float> patched;
  if (mask && valid < samples) {
    patched = d.heights;
    for (uint64_t i = 0; i < samples; ++i)
      if (is_nodata(mask, i)) patched[i] = lowest;
    heights = &patched;
  }
  const std::vector<PyramidLevel> levels = pyramid_layout(d.width, d.height);
  const uint64_t nodes = levels.back().offset + 1;
  std::vector<float> pyramid(2 * nodes);
  for_each_node(
      d.width, d.height, heights->data(), mask, levels, [&](uint64_t node) { return pyramid.data() + 2 * node; },
      [&](size_t k, uint32_t i, uint32_t j, float lo, float hi) {
        uint64_t node = levels[k].offset + uint64_t(j) * levels[k].nx + i;
        pyramid[2 * node] = lo;
        pyramid[2 * node + 1] = hi;
      });
  const Georeference& g = d.geo;
  if (std::string problem = georeference_problem(g, pyramid[2 * levels.back().offset],
                                                 pyramid[2 * levels.back().offset + 1], d.width, d.height);
      !problem.empty())
    bad_data(problem);
  const double georef[kGeorefCount] = {g.spacing_x_m,
                                       g.spacing_y_m,
                                       g.exaggeration,
                                       g.origin_x,
                                       g.origin_y,
                                       g.step_x,
                                       g.step_y,
                                       pyramid[2 * levels.back().offset],
                                       pyramid[2 * levels.back().offset + 1]};
  const std::vector<uint8_t> crs = string_table({g.crs_wkt});
  const std::vector<uint8_t> prov =
      string_table({d.source_path, d.source_hash, d.settings_json.empty() ? "{}" : d.settings_json, version_string()});

  struct Out {
    uint32_t id, count;
    const void* data;
    uint64_t size;
  };
  std::vector<Out> sections = {{kHeights, uint32_t(samples), heights->data(), 4 * samples}};
  if (mask) sections.push_back({kNodata, uint32_t(mask_bytes(samples)), mask, mask_bytes(samples)});
  sections.push_back({kPyramid, uint32_t(nodes), pyramid.data(), 8 * nodes});
  sections.push_back({kGeoref, kGeorefCount, georef, sizeof georef});
  sections.push_back({kCrs, 1, crs.data(), crs.size()});
  sections.push_back({kProvenance, 4, prov.data(), prov.size()});

  auto align = [](uint64_t x) { return (x + kAlignment - 1) / kAlignment * kAlignment; };
  std::vector<uint64_t> offsets;
  uint64_t cursor = kHeaderSize + kEntrySize * sections.size();
  for (const Out& s : sections) {
    cursor = align(cursor);
    offsets.push_back(cursor);
    cursor += s.size;
  }
  const uint64_t file_size = cursor;
  std::vector<uint8_t> head(kHeaderSize + kEntrySize * sections.size(), 0);
  auto put32 = [&](uint64_t at, uint32_t x) { std::memcpy(head.data() + at, &x, 4); };
  auto put64 = [&](uint64_t at, uint64_t x) { std::memcpy(head.data() + at, &x, 8); };
  std::memcpy(head.data(), kMagic, sizeof kMagic);
  put32(8, kFormatVersion);
  put32(12, kHeaderSize);
  put64(16, file_size);
  put32(24, d.width);
  put32(28, d.height);
  put32(32, uint32_t(sections.size()));
  put32(36, kEntrySize);
  put64(40, kHeaderSize);
  put32(48, d.tile_level);
  put32(52, (g.pixel_is_point ? kFlagPixelIsPoint : 0) | (mask ? kFlagHasNodata : 0) |
                (g.geographic ? kFlagGeographic : 0));
  for (size_t i = 0; i < sections.size(); ++i) {
    const Out& s = sections[i];
    const SectionRule& r = kRules[s.id];
    uint64_t e = kHeaderSize + kEntrySize * i;
    put32(e, s.id);
    put32(e + 4, r.type);
    put32(e + 8, r.components);
    put32(e + 12, s.count);
    put64(e + 16, offsets[i]);
    put64(e + 24, s.size);
  }
  emit(0, head.data(), head.size());
  for (size_t i = 0; i < sections.size(); ++i) emit(offsets[i], sections[i].data, sections[i].size);
  return file_size;
}

}  // namespace

std::vector<uint8_t> encode_heightmap(const HeightmapData& data) {
  std::vector<uint8_t> out;
  uint64_t size = emit_heightmap(data, [&](uint64_t offset, const void* p, uint64_t n) {
    if (out.size() < offset + n) out.resize(offset + n, 0);
    if (n) std::memcpy(out.data() + offset, p, n);
  });
  out.resize(size, 0);
  try {
    (void)HeightmapFile::from_memory(out.data(), out.size(), "<heightmap being written>");
  } catch (const InputError& e) {
    bad_data(e.what());
  }
  return out;
}

void write_heightmap(const std::string& path, const HeightmapData& data) {
  AtomicOutput output(path);
  {
    FILE* f = std::fopen(output.temp_path().c_str(), "wb");
    if (!f) throw OutputError(path, std::string("cannot create temporary file: ") + std::strerror(errno));
    uint64_t written = 0;
    bool ok = true;
    static const uint8_t zeros[kAlignment] = {};
    uint64_t size = 0;
    try {
      size = emit_heightmap(data, [&](uint64_t offset, const void* p, uint64_t n) {
        while (ok && written < offset) {
          uint64_t k = std::min<uint64_t>(offset - written, kAlignment);
          ok = std::fwrite(zeros, 1, k, f) == k;
          written += k;
        }
        if (ok && n) ok = std::fwrite(p, 1, n, f) == n;
        written += n;
      });
    } catch (...) {
      std::fclose(f);
      throw;
    }
    while (ok && written < size) {
      uint64_t k = std::min<uint64_t>(size - written, kAlignment);
      ok = std::fwrite(zeros, 1, k, f) == k;
      written += k;
    }
    if (std::fclose(f) != 0) ok = false;
    if (!ok) throw OutputError(path, "write failed (disk full?)");
  }
  // The writer never leaves what the reader would refuse: validate the written bytes.
  try {
    (void)HeightmapFile::open(output.temp_path());
  } catch (const InputError& e) {
    bad_data(e.what());
  }
  output.commit();
}

}  // namespace nytr::heightmap
