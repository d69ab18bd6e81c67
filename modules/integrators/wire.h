// integrators/wire.h — the little-endian byte layout of what tile tasks return (TileStats,
// Splats): explicit fields, no memcpy of structs, a trailing xxHash64 checksum. Internal to the
// module.
#pragma once

#include <bit>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/file.h"

namespace nytr::integrators::wire {

static_assert(std::endian::native == std::endian::little, "task results assume a little-endian host");

class Writer {
 public:
  std::vector<uint8_t> bytes;
  template <class T>
  void put(const T& v) {
    put_bytes(&v, sizeof(T));
  }
  // Grown, then copied into: GCC 12's -Wstringop-overflow misreads vector::insert of a few bytes.
  void put_bytes(const void* data, size_t n) {
    if (n == 0) return;
    const size_t at = bytes.size();
    bytes.resize(at + n);
    std::memcpy(bytes.data() + at, data, n);
  }
  // Appends the checksum of everything written so far.
  void finish() { put(hash_bytes(bytes.data(), bytes.size())); }
};

class Reader {
 public:
  // Checks the magic and the trailing checksum of [data, data + size).
  Reader(const uint8_t* data, size_t size, const char* what, const char magic[4])
      : data_(data), size_(size), what_(what) {
    if (size < 12 || std::memcmp(data, magic, 4) != 0)
      throw InputError(what_, "byte 0", std::string("not ") + what_ + " (bad magic number)");
    uint64_t stored;
    std::memcpy(&stored, data + size - 8, 8);
    if (stored != hash_bytes(data, size - 8))
      throw InputError(what_, "byte " + std::to_string(size - 8), "checksum mismatch (corrupt or truncated data)");
    size_ -= 8;
    pos_ = 4;
  }
  [[noreturn]] void fail(const std::string& message) const {
    throw InputError(what_, "byte " + std::to_string(pos_), message);
  }
  template <class T>
  T get(const char* what) {
    if (sizeof(T) > size_ - pos_)
      fail(std::string("truncated: ") + what + " needs " + std::to_string(sizeof(T)) + " bytes, " +
           std::to_string(size_ - pos_) + " left");
    T v;
    std::memcpy(&v, data_ + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  // Moves past `n` bytes that the caller reads in place at data + pos().
  void skip(size_t n) {
    if (n > size_ - pos_)
      fail("truncated: " + std::to_string(n) + " bytes needed, " + std::to_string(size_ - pos_) + " left");
    pos_ += n;
  }
  size_t pos() const { return pos_; }
  size_t left() const { return size_ - pos_; }
  void expect_end() const {
    if (pos_ != size_) fail(std::to_string(size_ - pos_) + " unexpected bytes after the data");
  }

 private:
  const uint8_t* data_;
  size_t size_, pos_ = 0;
  const char* what_;
};

}  // namespace nytr::integrators::wire
