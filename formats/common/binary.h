// common/binary.h — the byte-level pieces every intermediate-file reader and writer shares
// (.nyg, .nyh): little-endian loads, UTF-8 checking, string tables, and the error that names the
// file, the byte offset and the section.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace nytr::formats {

inline uint32_t load_u32(const uint8_t* p) {
  uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}
inline uint64_t load_u64(const uint8_t* p) {
  uint64_t v;
  std::memcpy(&v, p, 8);
  return v;
}
inline float load_f32(const uint8_t* p) {
  float v;
  std::memcpy(&v, p, 4);
  return v;
}
inline double load_f64(const uint8_t* p) {
  double v;
  std::memcpy(&v, p, 8);
  return v;
}
inline void put_u32(std::vector<uint8_t>& out, uint32_t v) {
  uint8_t b[4];
  std::memcpy(b, &v, 4);
  out.insert(out.end(), b, b + 4);
}

// Offset of the first byte that breaks UTF-8 (or is NUL), or std::string::npos.
size_t find_bad_utf8(const uint8_t* s, size_t n);
// 16 lower-case hex digits (an xxHash64 as core/file.h prints it).
bool is_hex16(const std::string& s);

// A string table: for each string, its length as u32 then its bytes. Strings longer than 4 GiB
// are a programming error (NYTR_CHECK).
std::vector<uint8_t> encode_string_table(const std::vector<std::string>& list);

// Validation of a file's bytes; every failure is an InputError "file:byte N (section S): ...".
struct ByteValidator {
  const std::string& name;
  const uint8_t* base;

  [[noreturn]] void fail(uint64_t byte, const char* section, const std::string& message) const;
  // Decodes the `count` strings of a string table that must fill [offset, offset + size) exactly,
  // each valid UTF-8 without NUL bytes.
  std::vector<std::string> strings(uint64_t offset, uint64_t size, uint32_t count, const char* section) const;
};

}  // namespace nytr::formats
