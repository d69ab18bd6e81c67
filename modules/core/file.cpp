#include "core/file.h"

#include <fcntl.h>
#include <unistd.h>
#include <xxhash.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/error.h"

namespace fs = std::filesystem;

namespace nytr {

AtomicOutput::AtomicOutput(std::string target) : target_(std::move(target)) {
  if (target_.empty()) throw OutputError(target_, "empty output path");
  fs::path p(target_);
  fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw OutputError(target_, "directory '" + dir.string() + "' does not exist");
  if (access(dir.c_str(), W_OK) != 0) throw OutputError(target_, "directory '" + dir.string() + "' is not writable");
  if (fs::is_directory(p, ec)) throw OutputError(target_, "is a directory");
  static std::atomic<unsigned> counter{0};
  // Keep the extension last so libraries that choose a format by extension still see it.
  temp_ = (dir / ("." + p.stem().string() + ".tmp" + std::to_string(getpid()) + "-" + std::to_string(counter++) +
                  p.extension().string()))
              .string();
  // Create the temporary file now: the only reliable writability test (root passes access() even
  // where the file system refuses new files), and it reserves the name.
  int fd = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) throw OutputError(target_, "cannot create a file in '" + dir.string() + "': " + std::strerror(errno));
  ::close(fd);
}

AtomicOutput::~AtomicOutput() {
  if (!committed_) std::remove(temp_.c_str());
}

void AtomicOutput::commit() {
  if (std::rename(temp_.c_str(), target_.c_str()) != 0)
    throw OutputError(target_, std::string("cannot rename temporary file into place: ") + std::strerror(errno));
  committed_ = true;
}

std::vector<uint8_t> read_file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", std::string("cannot open: ") + std::strerror(errno));
  std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw InputError(path, "", "read error");
  return bytes;
}

std::string read_file_text(const std::string& path) {
  auto b = read_file_bytes(path);
  return std::string(b.begin(), b.end());
}

std::string file_extension(const std::string& path) {
  std::string e = fs::path(path).extension().string();
  if (!e.empty() && e[0] == '.') e.erase(0, 1);
  for (char& c : e) c = char(std::tolower(static_cast<unsigned char>(c)));
  return e;
}

std::string parent_directory(const std::string& path) {
  fs::path p = fs::path(path).parent_path();
  return p.empty() ? "." : p.string();
}

std::string resolve_path(const std::string& base_dir, const std::string& path) {
  fs::path p(path);
  if (p.is_absolute()) return p.lexically_normal().string();
  return (fs::path(base_dir) / p).lexically_normal().string();
}

uint64_t hash_bytes(const void* data, size_t size, uint64_t seed) { return XXH64(data, size, seed); }

std::string hash_hex(uint64_t h) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::string hash_file_hex(const std::string& path) {
  auto b = read_file_bytes(path);
  return hash_hex(hash_bytes(b.data(), b.size()));
}

}  // namespace nytr
