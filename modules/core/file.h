// core/file.h — safe output and plain input helpers.
//
// AtomicOutput writes to a temporary name beside the target and renames it into place on commit(),
// so a failed or interrupted run never leaves a truncated file under the real name (DESIGN.md §7).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace nytr {

class AtomicOutput {
 public:
  // Checks that the target's directory exists and is writable (throws OutputError otherwise) and
  // picks a unique temporary name in it.
  explicit AtomicOutput(std::string target);
  ~AtomicOutput();  // removes the temporary file unless committed
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;

  const std::string& temp_path() const { return temp_; }
  const std::string& target() const { return target_; }
  void commit();  // rename temp -> target (throws OutputError)

 private:
  std::string target_, temp_;
  bool committed_ = false;
};

// Whole file as bytes; throws InputError naming the file when it cannot be read.
std::vector<uint8_t> read_file_bytes(const std::string& path);
std::string read_file_text(const std::string& path);

// Lower-case extension without the dot ("OBJ" -> "obj"); empty if none.
std::string file_extension(const std::string& path);
std::string parent_directory(const std::string& path);  // "" -> "."
// `path` made absolute relative to `base_dir` when it is relative.
std::string resolve_path(const std::string& base_dir, const std::string& path);

// Content hashes (xxHash64), printed as 16 hex digits: the provenance of intermediate files.
uint64_t hash_bytes(const void* data, size_t size, uint64_t seed = 0);
std::string hash_hex(uint64_t h);
std::string hash_file_hex(const std::string& path);

}  // namespace nytr
