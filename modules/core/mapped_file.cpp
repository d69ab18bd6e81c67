#include "core/mapped_file.h"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <new>
#include <utility>

#include "core/error.h"
#include "core/file.h"

namespace nytr {

namespace {
constexpr size_t kAlignment = 64;
}

MappedFile MappedFile::map(const std::string& path) {
  MappedFile f;
  uint64_t size = 0;
  int fd = open_input_file(path, kMaxInputBytes, &size);  // a regular file: no FIFO, device or directory
  f.size_ = size_t(size);
  if (f.size_ > 0) {
    void* m = mmap(nullptr, f.size_, PROT_READ, MAP_PRIVATE, fd, 0);
    if (m == MAP_FAILED) {
      int err = errno;
      ::close(fd);
      throw InputError(path, "", std::string("cannot map: ") + std::strerror(err));
    }
    f.map_ = m;
    f.map_size_ = f.size_;
    f.data_ = static_cast<const uint8_t*>(m);
  }
  ::close(fd);
  return f;
}

MappedFile MappedFile::copy(const void* data, size_t size) {
  MappedFile f;
  size_t alloc = std::max<size_t>(kAlignment, (size + kAlignment - 1) / kAlignment * kAlignment);
  f.heap_ = static_cast<uint8_t*>(::operator new[](alloc, std::align_val_t(kAlignment)));
  std::memset(f.heap_, 0, alloc);
  if (size) std::memcpy(f.heap_, data, size);
  f.data_ = f.heap_;
  f.size_ = size;
  return f;
}

MappedFile::MappedFile(MappedFile&& o) noexcept
    : data_(std::exchange(o.data_, nullptr)),
      size_(std::exchange(o.size_, 0)),
      map_(std::exchange(o.map_, nullptr)),
      map_size_(std::exchange(o.map_size_, 0)),
      heap_(std::exchange(o.heap_, nullptr)) {}

MappedFile& MappedFile::operator=(MappedFile&& o) noexcept {
  if (this != &o) {
    release();
    data_ = std::exchange(o.data_, nullptr);
    size_ = std::exchange(o.size_, 0);
    map_ = std::exchange(o.map_, nullptr);
    map_size_ = std::exchange(o.map_size_, 0);
    heap_ = std::exchange(o.heap_, nullptr);
  }
  return *this;
}

MappedFile::~MappedFile() { release(); }

void MappedFile::release() {
  if (map_) munmap(map_, map_size_);
  if (heap_) ::operator delete[](heap_, std::align_val_t(kAlignment));
  map_ = nullptr;
  heap_ = nullptr;
}

}  // namespace nytr
