// core/mapped_file.h — a read-only file mapped into memory, or an aligned in-memory copy.
//
// What the intermediate-file readers (.nyg, .nyh) stand on: the bytes stay where the kernel mapped
// them, so arrays can go to Embree without copying; from_memory copies into a 64-byte-aligned
// buffer (fuzzing, tests) so the same validation and alignment rules hold.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace nytr {

class MappedFile {
 public:
  // Maps `path`; InputError naming the file when it cannot be opened, is not a regular file or
  // cannot be mapped. An empty file maps to size 0.
  static MappedFile map(const std::string& path);
  // A 64-byte-aligned copy of `size` bytes (padded to a multiple of 64 with zeros).
  static MappedFile copy(const void* data, size_t size);

  MappedFile(MappedFile&& other) noexcept;
  MappedFile& operator=(MappedFile&& other) noexcept;
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  ~MappedFile();

  const uint8_t* data() const { return data_; }
  size_t size() const { return size_; }

 private:
  MappedFile() = default;
  void release();
  const uint8_t* data_ = nullptr;
  size_t size_ = 0;
  void* map_ = nullptr;
  size_t map_size_ = 0;
  uint8_t* heap_ = nullptr;
};

}  // namespace nytr
