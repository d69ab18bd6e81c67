// irradiance/nyi.h — the .nyi irradiance-cache file (formats/irradiance/SPEC.md): the record as
// stored, the writer and the validating, mmap-backed reader.
#pragma once

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/mapped_file.h"
#include "core/math.h"

namespace nytr::irradiance {

inline constexpr uint32_t kFormatVersion = 1;

// One cache record, 112 bytes (little-endian floats): the indirect irradiance E at (p, n), the
// validity radius R (the harmonic mean distance of the hemisphere samples, clamped; Ward et al.
// 1988), and per colour channel the rotational and translational gradients (Ward & Heckbert 1992):
// E(x, n') ≈ E + (n × n')·rot + (x - p)·trans.
struct Record {
  float p[3];
  float n[3];
  float E[3];
  float radius;
  float rot[3][3];    // rot[c] = gradient of channel c w.r.t. rotation (a vector)
  float trans[3][3];  // trans[c] = gradient of channel c w.r.t. translation

  Vec3 position() const { return {p[0], p[1], p[2]}; }
  Vec3 normal() const { return {n[0], n[1], n[2]}; }
  Color irradiance() const { return {E[0], E[1], E[2]}; }
  Vec3 rot_gradient(int c) const { return {rot[c][0], rot[c][1], rot[c][2]}; }
  Vec3 trans_gradient(int c) const { return {trans[c][0], trans[c][1], trans[c][2]}; }
};
static_assert(sizeof(Record) == 112);

struct CacheInfo {
  std::string scene;                                   // scene file the cache was baked for
  std::string scene_key;                               // 16 hex digits (what the irradiance depends on)
  nlohmann::json settings = nlohmann::json::object();  // baking settings (a, passes, rays, estimator, ...)
  std::string tool_version;                            // filled by the writer
};

void write_cache(const std::string& path, const std::vector<Record>& records, const CacheInfo& info);
std::vector<uint8_t> encode_cache(const std::vector<Record>& records, const CacheInfo& info);

class CacheFile {
 public:
  static CacheFile open(const std::string& path);
  static CacheFile from_memory(const void* data, size_t size, const std::string& name = "<memory>");
  CacheFile(CacheFile&&) noexcept;
  CacheFile& operator=(CacheFile&&) noexcept;
  ~CacheFile();

  const Record* records() const { return records_; }
  size_t size() const { return count_; }
  const CacheInfo& info() const { return info_; }
  const std::string& path() const { return path_; }
  uint64_t file_size() const { return file_size_; }
  uint32_t version() const { return version_; }
  // InputError unless the cache was baked for a scene with this key.
  void require_scene(const std::string& scene_key) const;

 private:
  CacheFile() = default;
  void validate();
  std::unique_ptr<MappedFile> file_;
  std::string path_;
  uint64_t file_size_ = 0;
  uint32_t version_ = 0;
  const Record* records_ = nullptr;
  size_t count_ = 0;
  CacheInfo info_;
};

}  // namespace nytr::irradiance
