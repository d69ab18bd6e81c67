// film/film_internal.h — what film.cpp and film_exr.cpp share; not part of the module's interface.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>

#include "film/film.h"

namespace nytr::film {

// Offsets of the accumulated sums inside one pixel's block of doubles.
namespace slot {
inline constexpr size_t L = 0, alpha = 3, emission = 4, direct = 7, indirect = 10;
inline constexpr size_t depth = 13, P = 14, N = 17, albedo = 20;
inline constexpr size_t light_groups = 23;  // 3 per group
// Effect channels follow the light groups (offset fx_base(layout)), 3 each, in this order; the
// last (fx.albedo) is primary-hit data.
inline constexpr size_t fx_count = 6;
inline constexpr const char* fx_names[fx_count] = {"fx.direct_diffuse",    "fx.direct_specular", "fx.indirect_diffuse",
                                                   "fx.indirect_specular", "fx.unshadowed",      "fx.albedo"};
inline size_t fx_base(const FilmLayout& l) { return light_groups + 3 * l.light_groups.size(); }
}  // namespace slot

struct IdEntry {
  uint32_t id;
  uint32_t count;  // samples whose primary hit had this id
};

// The id covering most of a pixel given its (id-sorted) coverage entries; escaped samples vote for
// kBackgroundId, ties go to the smaller id.
uint32_t majority_id(const IdEntry* begin, const IdEntry* end, uint64_t samples, uint64_t hits);

// A small list of (id, count) sorted by id — sorted, so that the contents do not depend on the
// order samples or tiles arrive in. Two entries inline (most pixels see one or two objects); more
// go to the heap.
class Film::IdList {
 public:
  IdList() = default;
  IdList(const IdList& o) { assign(o); }
  IdList(IdList&& o) noexcept { steal(o); }
  IdList& operator=(const IdList& o) {
    if (this != &o) {
      release();
      assign(o);
    }
    return *this;
  }
  IdList& operator=(IdList&& o) noexcept {
    if (this != &o) {
      release();
      steal(o);
    }
    return *this;
  }
  ~IdList() { release(); }

  void add(uint32_t id, uint32_t count);
  uint32_t size() const { return size_; }
  const IdEntry* data() const { return capacity_ > kInline ? heap_ : inline_; }
  const IdEntry* begin() const { return data(); }
  const IdEntry* end() const { return data() + size_; }

 private:
  static constexpr uint32_t kInline = 2;
  IdEntry* mutable_data() { return capacity_ > kInline ? heap_ : inline_; }
  void assign(const IdList& o);
  void steal(IdList& o) noexcept;
  void release() noexcept;

  uint32_t size_ = 0, capacity_ = kInline;
  union {
    IdEntry inline_[kInline]{};
    IdEntry* heap_;
  };
};

// Every OpenEXR file nytr reads is first checked here (exr_bounds.cpp), before OpenEXR allocates for
// what its header says: the headers (at most kMaxExrHeaderBytes) parse, every attribute fits in the
// file, a preview's size matches its bytes, no part is deep, and each part's chunk offset table and
// data window (its channels' bytes, with the largest ratio its compression can reach) fit in the
// bytes after the headers; tiles are at most kMaxExrTileBytes. Throws InputError naming the file
// and the byte or part.
inline constexpr uint64_t kMaxExrHeaderBytes = uint64_t(128) << 20;
inline constexpr uint64_t kMaxExrTileBytes = uint64_t(256) << 20;
void check_exr_bounds(const std::string& path);

}  // namespace nytr::film
