// What the file-reading fuzz targets share: the readers open paths, so each input is written to a
// private folder (made once per process under $TMPDIR, removed at exit) beside fixed companion
// files (a material library, a buffer, a texture) that inputs may reference.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

namespace nytr::fuzz {

inline void write_file(const std::string& path, const void* data, size_t size) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(static_cast<const char*>(data), std::streamsize(size));
}
inline void write_file(const std::string& path, std::string_view text) { write_file(path, text.data(), text.size()); }

// The process's folder, with a trailing '/'. Removed at exit through a plain buffer: the atexit
// handler runs after function-local statics made later are gone.
inline const std::string& folder() {
  static char removed_at_exit[4096];
  static const std::string dir = [] {
    const char* tmp = std::getenv("TMPDIR");
    std::string templ = std::string(tmp && *tmp ? tmp : "/tmp") + "/nytr-fuzz-XXXXXX";
    if (templ.size() >= sizeof removed_at_exit || !mkdtemp(templ.data())) std::abort();
    std::memcpy(removed_at_exit, templ.c_str(), templ.size() + 1);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(removed_at_exit, ec);
    });
    return templ + "/";
  }();
  return dir;
}

// True when `s` is valid UTF-8 (no overlong forms, surrogates or code points above U+10FFFF)
// without C0 or C1 control characters or DEL: what names in a .nyg must be.
inline bool printable_utf8(std::string_view s) {
  auto at = [&](size_t i) { return static_cast<unsigned char>(s[i]); };
  for (size_t i = 0; i < s.size();) {
    const unsigned c = at(i);
    if (c < 0x80) {
      if (c < 0x20 || c == 0x7f) return false;
      ++i;
      continue;
    }
    int n;
    unsigned cp;
    if (c >= 0xc2 && c <= 0xdf)
      n = 1, cp = c & 0x1f;
    else if (c >= 0xe0 && c <= 0xef)
      n = 2, cp = c & 0x0f;
    else if (c >= 0xf0 && c <= 0xf4)
      n = 3, cp = c & 0x07;
    else
      return false;
    if (i + size_t(n) >= s.size()) return false;
    for (int k = 1; k <= n; ++k) {
      const unsigned b = at(i + size_t(k));
      if ((b & 0xc0) != 0x80) return false;
      cp = (cp << 6) | (b & 0x3f);
    }
    if ((n == 2 && cp < 0x800) || (n == 3 && (cp < 0x10000 || cp > 0x10ffff)) || (cp >= 0xd800 && cp <= 0xdfff) ||
        (cp >= 0x80 && cp <= 0x9f))
      return false;
    i += size_t(n) + 1;
  }
  return true;
}

}  // namespace nytr::fuzz
