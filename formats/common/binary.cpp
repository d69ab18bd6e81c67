#include "common/binary.h"

#include <limits>

#include "core/check.h"
#include "core/error.h"

namespace nytr::formats {

size_t find_bad_utf8(const uint8_t* s, size_t n) {
  size_t i = 0;
  while (i < n) {
    uint8_t c = s[i];
    if (c == 0) return i;
    if (c < 0x80) {
      ++i;
      continue;
    }
    size_t len;
    uint8_t lo = 0x80, hi = 0xbf;  // allowed range of the second byte
    if (c >= 0xc2 && c <= 0xdf)
      len = 2;
    else if (c >= 0xe0 && c <= 0xef) {
      len = 3;
      if (c == 0xe0) lo = 0xa0;  // overlong
      if (c == 0xed) hi = 0x9f;  // surrogates
    } else if (c >= 0xf0 && c <= 0xf4) {
      len = 4;
      if (c == 0xf0) lo = 0x90;
      if (c == 0xf4) hi = 0x8f;
    } else
      return i;
    if (n - i < len) return i;
    if (s[i + 1] < lo || s[i + 1] > hi) return i + 1;
    for (size_t k = 2; k < len; ++k)
      if ((s[i + k] & 0xc0) != 0x80) return i + k;
    i += len;
  }
  return std::string::npos;
}

bool is_hex16(const std::string& s) {
  if (s.size() != 16) return false;
  for (char c : s)
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  return true;
}

std::vector<uint8_t> encode_string_table(const std::vector<std::string>& list) {
  std::vector<uint8_t> out;
  for (const std::string& s : list) {
    NYTR_CHECK(s.size() <= std::numeric_limits<uint32_t>::max());
    put_u32(out, uint32_t(s.size()));
    out.insert(out.end(), s.begin(), s.end());
  }
  return out;
}

void ByteValidator::fail(uint64_t byte, const char* section, const std::string& message) const {
  std::string where = "byte " + std::to_string(byte);
  if (section) where += std::string(" (section ") + section + ")";
  throw InputError(name, where, message);
}

std::vector<std::string> ByteValidator::strings(uint64_t offset, uint64_t size, uint32_t count, const char* sec) const {
  if (count > size / 4)
    fail(offset, sec, std::to_string(count) + " strings cannot fit in " + std::to_string(size) + " bytes");
  std::vector<std::string> out;
  out.reserve(count);
  uint64_t pos = offset, end = offset + size;
  for (uint32_t i = 0; i < count; ++i) {
    if (end - pos < 4) fail(pos, sec, "string " + std::to_string(i) + ": length runs past the end of the section");
    uint32_t len = load_u32(base + pos);
    if (len > end - pos - 4)
      fail(pos, sec,
           "string " + std::to_string(i) + ": length " + std::to_string(len) + " runs past the end of the section (" +
               std::to_string(end - pos - 4) + " bytes left)");
    pos += 4;
    size_t bad = find_bad_utf8(base + pos, len);
    if (bad != std::string::npos)
      fail(pos + bad, sec,
           "string " + std::to_string(i) + (base[pos + bad] == 0 ? " contains a NUL byte" : " is not valid UTF-8"));
    out.emplace_back(reinterpret_cast<const char*>(base + pos), len);
    pos += len;
  }
  if (pos != end)
    fail(pos, sec, std::to_string(end - pos) + " stray bytes after the last of " + std::to_string(count) + " strings");
  return out;
}

}  // namespace nytr::formats
