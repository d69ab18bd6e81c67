// integrators/prepared_state.h — the byte layout of an integrator's prepared state (integrator.h):
// a 4-byte magic naming the integrator, a u32 version, the fields, and a trailing xxHash64 of all
// that. The reader checks magic, version and checksum before anything is read, and every length
// against the bytes left, throwing RuntimeError ("sppm prepared state: ..."): a corrupt or truncated
// blob is refused, never read past. Little-endian hosts only (as the task results, wire.h).
#pragma once

#include <bit>
#include <cstdint>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

#include "core/error.h"
#include "core/file.h"

namespace nytr::integrators::state {

static_assert(std::endian::native == std::endian::little, "prepared states assume a little-endian host");

class Writer {
 public:
  Writer(const char magic[4], uint32_t version) {
    put_bytes(magic, 4);
    put(version);
  }
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    put_bytes(&v, sizeof(T));
  }
  // A u64 count, then the elements' bytes.
  template <class T>
  void put_vector(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    put(uint64_t(v.size()));
    if (!v.empty()) put_bytes(v.data(), v.size() * sizeof(T));
  }
  // Grown, then copied into (as wire::Writer: GCC 12 misreads vector::insert of a few bytes).
  void put_bytes(const void* data, size_t n) {
    if (n == 0) return;
    const size_t at = bytes_.size();
    bytes_.resize(at + n);
    std::memcpy(bytes_.data() + at, data, n);
  }
  // The bytes with their checksum appended.
  std::vector<uint8_t> finish() {
    const uint64_t h = hash_bytes(bytes_.data(), bytes_.size());
    put(h);
    return std::move(bytes_);
  }

 private:
  std::vector<uint8_t> bytes_;
};

class Reader {
 public:
  // `what` names the state in errors ("sppm prepared state").
  Reader(const uint8_t* data, size_t size, std::string what, const char magic[4], uint32_t version)
      : data_(data), size_(size), what_(std::move(what)) {
    if (size < 16 || std::memcmp(data, magic, 4) != 0) fail("not this integrator's (bad magic number)");
    uint64_t stored;
    std::memcpy(&stored, data + size - 8, 8);
    if (stored != hash_bytes(data, size - 8)) fail("checksum mismatch (corrupt or truncated data)");
    size_ -= 8;
    pos_ = 4;
    const uint32_t v = get<uint32_t>("version");
    if (v != version) fail("version " + std::to_string(v) + ", expected " + std::to_string(version));
  }
  [[noreturn]] void fail(const std::string& message) const {
    throw RuntimeError(what_ + ": byte " + std::to_string(pos_) + ": " + message);
  }
  template <class T>
  T get(const char* what) {
    static_assert(std::is_trivially_copyable_v<T>);
    if (sizeof(T) > size_ - pos_) truncated(what, sizeof(T));
    T v;
    std::memcpy(&v, data_ + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  // A put_vector's elements; at most `max_count` of them.
  template <class T>
  std::vector<T> get_vector(const char* what, uint64_t max_count = UINT64_MAX) {
    static_assert(std::is_trivially_copyable_v<T>);
    const uint64_t n = get<uint64_t>(what);
    if (n > max_count)
      fail(std::string(what) + ": " + std::to_string(n) + " entries, at most " + std::to_string(max_count));
    if (n > (size_ - pos_) / sizeof(T)) truncated(what, size_t(n) * sizeof(T));
    std::vector<T> v(static_cast<size_t>(n));
    if (n > 0) std::memcpy(static_cast<void*>(v.data()), data_ + pos_, size_t(n) * sizeof(T));
    pos_ += size_t(n) * sizeof(T);
    return v;
  }
  void expect_end() const {
    if (pos_ != size_) fail(std::to_string(size_ - pos_) + " unexpected bytes after the state");
  }

 private:
  [[noreturn]] void truncated(const char* what, size_t need) const {
    fail(std::string("truncated: ") + what + " needs " + std::to_string(need) + " bytes, " +
         std::to_string(size_ - pos_) + " left");
  }
  const uint8_t* data_;
  size_t size_, pos_ = 0;
  std::string what_;
};

}  // namespace nytr::integrators::state
