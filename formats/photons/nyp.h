// photons/nyp.h — the .nyp photon-map file (formats/photons/SPEC.md): the photon record, the
// left-balanced kd-tree the photons are stored in (queried in place, straight from the mapping),
// the writer and the validating, mmap-backed reader.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/mapped_file.h"
#include "core/math.h"

namespace nytr::photons {

inline constexpr uint32_t kFormatVersion = 2;

// One photon, 40 bytes, as stored in the file (little-endian floats). `flags` bits 0-1 are the
// split axis of the kd-tree node the photon is (0 x, 1 y, 2 z, 3 a leaf); bits 8-15 the number of
// bounces before it was stored (1 = the first surface it hit); other bits zero.
struct Photon {
  float p[3];
  uint32_t flags;
  float power[3];  // flux in W, already divided by the number of emitted photons
  float wi[3];     // unit direction towards where the photon came from

  Vec3 position() const { return {p[0], p[1], p[2]}; }
  Vec3 direction() const { return {wi[0], wi[1], wi[2]}; }
  Color flux() const { return {power[0], power[1], power[2]}; }
  int axis() const { return int(flags & 3u); }
  int bounces() const { return int((flags >> 8) & 0xffu); }
};
static_assert(sizeof(Photon) == 40);

inline constexpr uint32_t kLeaf = 3;

// Reorders `photons` into a left-balanced kd-tree in heap order (Jensen 2001, §6.3: node i has its
// children at 2i+1 and 2i+2, no pointers), each node's axis the widest of its subtree's bounds;
// sets the axis bits of `flags`. Deterministic: ties are broken by the original order, so the tree
// is the same bytes for any `threads` (0: all cores; the subtrees below the top levels are built in
// parallel, each a disjoint range of photons and of heap positions).
void build_kdtree(std::vector<Photon>& photons, int threads = 1);

// Size of the left subtree of a left-balanced tree of n ≥ 1 nodes.
size_t left_subtree_size(size_t n);

// The queries over a heap-ordered array (a PhotonMap from a file, or a vector just built).
struct Neighbour {
  uint32_t index;
  float dist2;
};
class PhotonTree {
 public:
  PhotonTree() = default;
  PhotonTree(const Photon* photons, size_t count) : p_(photons), n_(count) {}
  size_t size() const { return n_; }
  const Photon* data() const { return p_; }
  const Photon& operator[](size_t i) const { return p_[i]; }
  // The k nearest photons to x within max_dist2 (squared distance), nearest first.
  void k_nearest(const Vec3& x, size_t k, float max_dist2, std::vector<Neighbour>& out) const;
  // Every photon within squared distance r2 of x, in tree order.
  void within(const Vec3& x, float r2, const std::function<void(uint32_t, float)>& fn) const;

 private:
  const Photon* p_ = nullptr;
  size_t n_ = 0;
};

// What a .nyp records beyond the photons (SPEC.md, "Metadata").
struct PhotonMapInfo {
  std::string scene;      // scene file the photons were shot in
  std::string scene_key;  // 16 hex digits: what the photons depend on (photon module's scene_key)
  nlohmann::json settings = nlohmann::json::object();  // shooting settings (counts, seed, depth, ...)
  uint64_t emitted_global = 0, emitted_caustic = 0;    // paths emitted for each map
  std::string tool_version;                            // filled by the writer
  // With irradiance records (Christensen 1999, photon_map's precomputed_irradiance): what they were
  // computed with, {"stride", "k", "max_radius", "density_filter"}; null without records.
  nlohmann::json irradiance;
};

// Writes the two maps and the irradiance records (each already a kd-tree: build_kdtree; the records
// need info.irradiance) through AtomicOutput. RuntimeError
// when the data breaks a rule of the format (the writer never writes a file the reader refuses),
// OutputError when the file cannot be written.
void write_photon_map(const std::string& path, const std::vector<Photon>& global, const std::vector<Photon>& caustic,
                      const PhotonMapInfo& info, const std::vector<Photon>& irradiance = {});
std::vector<uint8_t> encode_photon_map(const std::vector<Photon>& global, const std::vector<Photon>& caustic,
                                       const PhotonMapInfo& info, const std::vector<Photon>& irradiance = {});

class PhotonMapFile {
 public:
  // Maps and validates; InputError(path, "byte N (section S)", message) on any fault.
  static PhotonMapFile open(const std::string& path);
  static PhotonMapFile from_memory(const void* data, size_t size, const std::string& name = "<memory>");
  PhotonMapFile(PhotonMapFile&&) noexcept;
  PhotonMapFile& operator=(PhotonMapFile&&) noexcept;
  ~PhotonMapFile();

  PhotonTree global() const { return global_; }
  PhotonTree caustic() const { return caustic_; }
  // The irradiance records (photon layout: position, power = irradiance E in W/m², wi = the unit
  // normal), empty when the file has none; info().irradiance says what they were made with.
  PhotonTree irradiance() const { return irradiance_; }
  const PhotonMapInfo& info() const { return info_; }
  const std::string& path() const { return path_; }
  uint64_t file_size() const { return size_; }
  uint32_t version() const { return version_; }
  // InputError unless the file was made for a scene with this key (exit 3: a file of another scene).
  void require_scene(const std::string& scene_key) const;

 private:
  PhotonMapFile() = default;
  void validate();
  std::unique_ptr<MappedFile> file_;
  std::string path_;
  uint64_t size_ = 0;
  uint32_t version_ = 0;
  PhotonTree global_, caustic_, irradiance_;
  PhotonMapInfo info_;
};

}  // namespace nytr::photons
