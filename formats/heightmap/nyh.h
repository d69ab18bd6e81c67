// heightmap/nyh.h — the .nyh height-grid file (formats/heightmap/SPEC.md): writer and read-only,
// mmap-backed reader.
//
// The reader validates every byte it hands out (header, section table, heights finite, no-data mask,
// the whole min-max pyramid recomputed and compared, georeference, CRS text, provenance) before use,
// so the arrays of a HeightmapFile can go to the intersector unchecked.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace nytr::heightmap {

inline constexpr uint32_t kFormatVersion = 1;
// Limits a reader and writer accept (SPEC.md "Header"): 2 <= W, H <= 2^20 and W * H <= 2^31, so a
// triangle index 2 * (y * W + x) + t fits in 32 bits.
inline constexpr uint32_t kMaxSide = 1u << 20;
inline constexpr uint64_t kMaxSamples = uint64_t(1) << 31;
inline constexpr uint32_t kDefaultTileLevel = 4;  // tiles of 16 x 16 cells (heightmap_bench: fastest within 8 B/sample)
inline constexpr uint32_t kMaxTileLevel = 12;

// One level of the min-max pyramid: level k >= 1 has nx * ny nodes, node (i, j) covering cells
// [i 2^k, (i+1) 2^k) x [j 2^k, (j+1) 2^k) clipped to the grid; `offset` counts nodes from the start
// of the pyramid section. Each node is a (min, max) float pair.
struct PyramidLevel {
  uint32_t nx = 0, ny = 0;
  uint64_t offset = 0;
};
// Levels 1..L (index 0 of the result is level 1), L the first level with a single node.
std::vector<PyramidLevel> pyramid_layout(uint32_t width, uint32_t height);
uint64_t pyramid_node_count(uint32_t width, uint32_t height);
// Marker of a node without any valid sample: (min, max) = (FLT_MAX, -FLT_MAX).
inline constexpr float kEmptyMin = 3.40282347e38f, kEmptyMax = -3.40282347e38f;

// Bit `i` (sample y * W + x) of a packed no-data mask, LSB first; a set bit means "no data".
inline bool is_nodata(const uint8_t* mask, uint64_t i) { return mask && ((mask[i >> 3] >> (i & 7)) & 1u); }
inline void set_nodata(std::vector<uint8_t>& mask, uint64_t i) { mask[i >> 3] |= uint8_t(1u << (i & 7)); }
inline uint64_t mask_bytes(uint64_t samples) { return (samples + 7) / 8; }

// Georeference (SPEC.md section 4). Rows are stored south to north, so sample (x, y) lies at
// CRS coordinates (origin_x + x step_x, origin_y + y step_y) and at local position
// (x spacing_x_m, y spacing_y_m, height * exaggeration) metres.
struct Georeference {
  double spacing_x_m = 1, spacing_y_m = 1;  // metres between neighbouring samples (> 0)
  double exaggeration = 1;                  // vertical exaggeration (> 0)
  double origin_x = 0, origin_y = 0;        // CRS coordinates of sample (0, 0), the south-west one
  double step_x = 1, step_y = 1;            // CRS units between samples (> 0)
  bool pixel_is_point = false;              // source samples are points (true) or pixel areas
  bool geographic = false;                  // CRS is geographic (steps in degrees)
  std::string crs_wkt;                      // may be empty (no CRS)
};

// Ranges a writer and reader accept (SPEC.md "Limits"): every value is used as float32 by the
// intersector, whose arithmetic (quantised tile ranges, squared distances) must stay finite and
// exact enough; the ranges hold any terrain with a wide margin.
inline constexpr double kMinSpacing = 1e-9, kMaxSpacing = 1e9;            // metres between samples
inline constexpr double kMinExaggeration = 1e-6, kMaxExaggeration = 1e6;  // vertical exaggeration
inline constexpr double kMaxAbsHeight = 1e9;                              // |height| in metres
inline constexpr double kMaxExtent = 1e15;  // metres: grid width x spacing, |height| x exaggeration

// Empty when `g` and the height range [height_min, height_max] of a width x height grid are within
// the limits above, otherwise what is wrong (naming the value, e.g. "exaggeration 1e-50 is outside
// [1e-06, 1e+06]").
std::string georeference_problem(const Georeference& g, double height_min, double height_max, uint32_t width,
                                 uint32_t height);

// What a builder fills and write_heightmap writes.
struct HeightmapData {
  uint32_t width = 0, height = 0;
  std::vector<float> heights;   // width * height, row 0 the southernmost; finite where valid
  std::vector<uint8_t> nodata;  // empty (all valid) or mask_bytes(width * height) packed bits
  uint32_t tile_level = kDefaultTileLevel;
  Georeference geo;
  std::string source_path, source_hash, settings_json;  // settings_json empty = "{}"
};

// Writes through AtomicOutput; heights at no-data samples are replaced by the lowest valid height
// (no NaN in the file). Throws OutputError when the file cannot be written and RuntimeError when
// `data` breaks a rule of the format (a builder bug): the written file is re-read and validated
// before it is renamed into place.
void write_heightmap(const std::string& path, const HeightmapData& data);
// Same bytes in memory (tests, fuzzing, polatsk blobs).
std::vector<uint8_t> encode_heightmap(const HeightmapData& data);

struct SectionInfo {
  uint32_t id = 0;
  std::string name;
  uint32_t element_type = 0, components = 0, count = 0;
  uint64_t offset = 0, size = 0;
};

class HeightmapFile {
 public:
  // Maps and validates; throws nytr::InputError(path, "byte N (section S)", message).
  static HeightmapFile open(const std::string& path);
  static HeightmapFile from_memory(const void* data, size_t size, const std::string& name = "<memory>");

  HeightmapFile(HeightmapFile&&) noexcept;
  HeightmapFile& operator=(HeightmapFile&&) noexcept;
  HeightmapFile(const HeightmapFile&) = delete;
  HeightmapFile& operator=(const HeightmapFile&) = delete;
  ~HeightmapFile();

  uint32_t width() const { return width_; }
  uint32_t height() const { return height_; }
  uint64_t sample_count() const { return uint64_t(width_) * height_; }
  uint64_t valid_count() const { return valid_count_; }
  const float* heights() const { return heights_; }       // 64-byte aligned, row 0 south
  const uint8_t* nodata_mask() const { return nodata_; }  // packed bits, or nullptr (all valid)
  bool is_nodata(uint64_t i) const { return heightmap::is_nodata(nodata_, i); }
  const float* pyramid() const { return pyramid_; }  // (min, max) pairs, levels per pyramid_layout()
  const std::vector<PyramidLevel>& levels() const { return levels_; }
  uint32_t tile_level() const { return tile_level_; }
  float height_min() const { return height_min_; }  // over valid samples, before exaggeration
  float height_max() const { return height_max_; }
  const Georeference& georeference() const { return geo_; }
  const std::string& source_path() const { return source_path_; }
  const std::string& source_hash() const { return source_hash_; }
  const std::string& settings_json() const { return settings_json_; }
  const std::string& tool_version() const { return tool_version_; }
  uint32_t version() const { return version_; }
  const std::string& path() const { return path_; }
  uint64_t file_size() const { return file_size_; }
  const std::vector<SectionInfo>& sections() const { return sections_; }

  struct Storage;

 private:
  HeightmapFile() = default;
  void validate();

  std::unique_ptr<Storage> storage_;
  std::string path_;
  uint32_t version_ = 0, width_ = 0, height_ = 0, tile_level_ = 0;
  uint64_t file_size_ = 0, valid_count_ = 0;
  const float* heights_ = nullptr;
  const uint8_t* nodata_ = nullptr;
  const float* pyramid_ = nullptr;
  std::vector<PyramidLevel> levels_;
  float height_min_ = 0, height_max_ = 0;
  Georeference geo_;
  std::string source_path_, source_hash_, settings_json_, tool_version_;
  std::vector<SectionInfo> sections_;
};

}  // namespace nytr::heightmap
