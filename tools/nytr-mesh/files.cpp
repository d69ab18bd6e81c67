// The files an import reads besides its input, and the names it keeps: references resolved against
// the model's folder (and kept inside it), the output checked against every input, names checked
// for UTF-8 without control characters.
#include <sys/stat.h>

#include <algorithm>
#include <filesystem>

#include "core/error.h"
#include "import.h"

namespace fs = std::filesystem;

namespace nytr::mesh {

std::string resolve_reference(const std::string& model, const std::string& ref, bool allow_outside,
                              const std::string& file, const std::string& where, const std::string& what,
                              const std::string& relative_to) {
  if (ref.empty()) throw InputError(file, where, what + ": empty file name");
  const fs::path folder = fs::absolute(fs::path(model)).parent_path().lexically_normal();
  fs::path p(ref);
  if (p.is_relative()) p = (relative_to.empty() ? folder : fs::absolute(fs::path(relative_to)).parent_path()) / p;
  p = p.lexically_normal();
  if (!allow_outside) {
    // Compared after resolving symbolic links, so a link inside the folder cannot point out of it.
    std::error_code ec;
    const fs::path real_folder = fs::weakly_canonical(folder, ec);
    const fs::path real = ec ? fs::path() : fs::weakly_canonical(p, ec);
    auto inside = [&](const fs::path& f, const fs::path& dir) {
      auto [d, _] = std::mismatch(dir.begin(), dir.end(), f.begin(), f.end());
      return d == dir.end() && f != dir;
    };
    if (ec || !inside(p, folder) || !inside(real, real_folder))
      throw InputError(file, where,
                       what + " '" + ref + "' is outside the model's folder " + folder.string() +
                           " (nytr-mesh --allow-outside-files reads it)");
  }
  return p.string();
}

bool same_file(const std::string& a, const std::string& b) {
  struct stat sa, sb;
  if (::stat(a.c_str(), &sa) != 0 || ::stat(b.c_str(), &sb) != 0) return false;
  return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

std::string name_problem(std::string_view s) {
  auto at = [&](size_t i) { return static_cast<unsigned char>(s[i]); };
  for (size_t i = 0; i < s.size();) {
    const unsigned c = at(i);
    const std::string byte = "byte " + std::to_string(i + 1) + " of the name";
    if (c < 0x80) {
      if (c < 0x20 || c == 0x7f) return "control character at " + byte;
      ++i;
      continue;
    }
    int n;
    unsigned cp;
    if (c >= 0xc2 && c <= 0xdf)
      n = 1, cp = c & 0x1fu;
    else if (c >= 0xe0 && c <= 0xef)
      n = 2, cp = c & 0x0fu;
    else if (c >= 0xf0 && c <= 0xf4)
      n = 3, cp = c & 0x07u;
    else
      return "invalid UTF-8 at " + byte;
    if (i + size_t(n) >= s.size()) return "invalid UTF-8 at " + byte + " (truncated sequence)";
    for (int k = 1; k <= n; ++k) {
      const unsigned b = at(i + size_t(k));
      if ((b & 0xc0u) != 0x80u) return "invalid UTF-8 at " + byte;
      cp = (cp << 6) | (b & 0x3fu);
    }
    if ((n == 2 && cp < 0x800) || (n == 3 && (cp < 0x10000 || cp > 0x10ffff)) || (cp >= 0xd800 && cp <= 0xdfff))
      return "invalid UTF-8 at " + byte;
    if (cp <= 0x9f) return "control character at " + byte;
    i += size_t(n) + 1;
  }
  return {};
}

void check_name(std::string_view name, const std::string& file, const std::string& where, const std::string& what) {
  if (std::string problem = name_problem(name); !problem.empty()) throw InputError(file, where, what + ": " + problem);
}

}  // namespace nytr::mesh
