#include "core/file.h"

#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>
#include <xxhash.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <memory>
#include <mutex>
#include <set>
#include <vector>

#include "core/error.h"

namespace fs = std::filesystem;

namespace nytr {

namespace {

// ---- The table of live temporaries, readable from a signal handler -------------------------------

constexpr int kTempSlots = 64;
struct TempSlot {
  std::atomic<int> state{0};  // 0 free, 1 being filled, 2 live
  char path[PATH_MAX];
};
TempSlot g_temps[kTempSlots];
std::atomic<unsigned> g_interrupts{0};
static_assert(std::atomic<int>::is_always_lock_free && std::atomic<unsigned>::is_always_lock_free);

int register_temporary(const std::string& path) {
  if (path.size() >= PATH_MAX) return -1;
  for (int i = 0; i < kTempSlots; ++i) {
    int expected = 0;
    if (g_temps[i].state.compare_exchange_strong(expected, 1)) {
      std::memcpy(g_temps[i].path, path.c_str(), path.size() + 1);
      g_temps[i].state.store(2);
      return i;
    }
  }
  return -1;  // table full: the file is still removed by the destructor or the next run
}

void unregister_temporary(int slot) {
  if (slot >= 0) g_temps[slot].state.store(0);
}

const std::string& host_tag() {
  static const std::string tag = [] {
    char name[256] = {};
    if (gethostname(name, sizeof name - 1) != 0) std::strcpy(name, "localhost");
    char buf[9];
    std::snprintf(buf, sizeof buf, "%08x", static_cast<unsigned>(XXH64(name, std::strlen(name), 0) & 0xffffffffu));
    return std::string(buf);
  }();
  return tag;
}

// Cuts `s` to at most `n` bytes without splitting a UTF-8 sequence.
std::string utf8_prefix(const std::string& s, size_t n) {
  if (s.size() <= n) return s;
  while (n > 0 && (static_cast<unsigned char>(s[n]) & 0xC0) == 0x80) --n;
  return s.substr(0, n);
}

extern "C" void on_fatal_signal(int sig) {
  remove_temporaries_now();
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

std::string file_kind(mode_t m) {
  if (S_ISDIR(m)) return "a directory";
  if (S_ISFIFO(m)) return "a FIFO (named pipe)";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISSOCK(m)) return "a socket";
  return "not a regular file";
}

void check_stat(const std::string& path, const struct stat& st, uint64_t max_bytes) {
  if (!S_ISREG(st.st_mode)) throw InputError(path, "", "is " + file_kind(st.st_mode) + ", not a regular file");
  if (uint64_t(st.st_size) > max_bytes)
    throw InputError(path, "",
                     "is " + std::to_string(uint64_t(st.st_size)) + " bytes, more than the limit of " +
                         std::to_string(max_bytes) + " bytes for this kind of file");
}

}  // namespace

void remove_temporaries_now() noexcept {
  for (auto& slot : g_temps)
    if (slot.state.load() == 2) ::unlink(slot.path);
}

void note_interrupt_signal() noexcept { g_interrupts.fetch_add(1); }

void install_signal_cleanup() {
  struct sigaction sa {};
  sa.sa_handler = on_fatal_signal;
  sigemptyset(&sa.sa_mask);
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) sigaction(sig, &sa, nullptr);
}

int remove_stale_temporaries(const std::string& dir) {
  const std::string prefix = ".nytr-" + host_tag() + "-";
  int removed = 0;
  std::error_code ec;
  for (fs::directory_iterator it(dir.empty() ? "." : dir, ec), end; !ec && it != end; it.increment(ec)) {
    std::string name = it->path().filename().string();
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    char* stop = nullptr;
    long pid = std::strtol(name.c_str() + prefix.size(), &stop, 10);
    if (pid <= 0 || *stop != '-' || pid == long(getpid())) continue;
    if (::kill(pid_t(pid), 0) == 0 || errno != ESRCH) continue;  // still running (or not ours to judge)
    if (!it->is_regular_file(ec)) continue;
    if (::unlink(it->path().c_str()) == 0) ++removed;
  }
  return removed;
}

AtomicOutput::AtomicOutput(std::string target) : target_(std::move(target)) {
  if (target_.empty()) throw OutputError(target_, "empty output path");
  fs::path p(target_);
  fs::path dir = p.parent_path().empty() ? fs::path(".") : p.parent_path();
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw OutputError(target_, "directory '" + dir.string() + "' does not exist");
  if (access(dir.c_str(), W_OK) != 0) throw OutputError(target_, "directory '" + dir.string() + "' is not writable");
  if (fs::is_directory(p, ec)) throw OutputError(target_, "is a directory");
  if (p.filename().string().size() > NAME_MAX) throw OutputError(target_, "file name longer than NAME_MAX bytes");
  {
    // Once per directory and process: a tool writing many files into one directory scans it once.
    static std::mutex mutex;
    static std::set<std::string> scanned;
    std::lock_guard<std::mutex> lock(mutex);
    if (scanned.insert(fs::absolute(dir, ec).lexically_normal().string()).second)
      remove_stale_temporaries(dir.string());
  }
  static std::atomic<unsigned> counter{0};
  // Keep the extension last so libraries that choose a format by extension still see it, and the
  // whole name within NAME_MAX (the stem is shortened; it only helps a human who finds the file).
  std::string prefix = ".nytr-" + host_tag() + "-" + std::to_string(getpid()) + "-" + std::to_string(counter++) + "-";
  std::string ext = utf8_prefix(p.extension().string(), NAME_MAX - prefix.size());
  std::string stem = utf8_prefix(p.stem().string(), NAME_MAX - prefix.size() - ext.size());
  temp_ = (dir / (prefix + stem + ext)).string();
  interrupts_ = g_interrupts.load();
  // Create the temporary file now: the only reliable writability test (root passes access() even
  // where the file system refuses new files), and it reserves the name.
  int fd = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) throw OutputError(target_, "cannot create a file in '" + dir.string() + "': " + std::strerror(errno));
  ::close(fd);
  slot_ = register_temporary(temp_);
}

AtomicOutput::~AtomicOutput() {
  if (!committed_) std::remove(temp_.c_str());
  unregister_temporary(slot_);
}

void AtomicOutput::commit() {
  if (g_interrupts.load() != interrupts_) {
    std::remove(temp_.c_str());
    committed_ = true;  // nothing left to remove
    unregister_temporary(slot_);
    slot_ = -1;
    throw RuntimeError("interrupted by a signal while writing " + target_ + ": not written");
  }
  if (std::rename(temp_.c_str(), target_.c_str()) != 0)
    throw OutputError(target_, std::string("cannot rename temporary file into place: ") + std::strerror(errno));
  committed_ = true;
  unregister_temporary(slot_);
  slot_ = -1;
}

uint64_t check_input_file(const std::string& path, uint64_t max_bytes) {
  if (path.empty()) throw InputError(path, "", "empty file name");
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw InputError(
        path, "", errno == ENOENT ? std::string("no such file") : std::string("cannot open: ") + std::strerror(errno));
  check_stat(path, st, max_bytes);
  return uint64_t(st.st_size);
}

int open_input_file(const std::string& path, uint64_t max_bytes, uint64_t* size) {
  check_input_file(path, max_bytes);  // the clear message before opening (a FIFO must not be opened blocking)
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
  if (fd < 0) throw InputError(path, "", std::string("cannot open: ") + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    int err = errno;
    ::close(fd);
    throw InputError(path, "", std::string("cannot read: ") + std::strerror(err));
  }
  try {
    check_stat(path, st, max_bytes);
  } catch (...) {
    ::close(fd);
    throw;
  }
  ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  if (size) *size = uint64_t(st.st_size);
  return fd;
}

std::vector<uint8_t> read_file_bytes(const std::string& path, uint64_t max_bytes) {
  uint64_t size = 0;
  int fd = open_input_file(path, max_bytes, &size);
  std::vector<uint8_t> bytes;
  try {
    // The size may be 0 for files of /proc and may change while reading: read to the end, capped.
    bytes.resize(size_t(std::min<uint64_t>(size, max_bytes)) + 1);
    size_t n = 0;
    for (;;) {
      if (n == bytes.size()) {
        if (n > max_bytes) break;
        bytes.resize(std::min<uint64_t>(max_bytes + 1, std::max<uint64_t>(4096, uint64_t(n) * 2)));
      }
      ssize_t r = ::read(fd, bytes.data() + n, bytes.size() - n);
      if (r < 0 && errno == EINTR) continue;
      if (r < 0)
        throw InputError(path, "byte " + std::to_string(n), std::string("read error: ") + std::strerror(errno));
      if (r == 0) break;
      n += size_t(r);
    }
    if (n > max_bytes)
      throw InputError(path, "",
                       "more than the limit of " + std::to_string(max_bytes) + " bytes for this kind of file");
    bytes.resize(n);
  } catch (...) {
    ::close(fd);
    throw;
  }
  ::close(fd);
  return bytes;
}

std::string read_file_text(const std::string& path, uint64_t max_bytes) {
  auto b = read_file_bytes(path, max_bytes);
  return std::string(b.begin(), b.end());
}

void check_output_not_input(const std::string& output, const std::vector<std::string>& inputs) {
  struct stat out {};
  if (output.empty() || ::stat(output.c_str(), &out) != 0) return;
  for (const std::string& in : inputs) {
    struct stat st {};
    if (in.empty() || ::stat(in.c_str(), &st) != 0) continue;
    if (st.st_dev == out.st_dev && st.st_ino == out.st_ino)
      throw UsageError("output '" + output + "' is the input '" + in + "'" +
                       (fs::path(output).lexically_normal() == fs::path(in).lexically_normal()
                            ? ""
                            : " (the same file through a link)") +
                       ": writing it would destroy the input; choose another output name");
  }
}

void check_output_extension(const std::string& output, const std::vector<std::string>& extensions,
                            const std::string& what) {
  std::string ext = file_extension(output);
  for (const std::string& e : extensions)
    if (ext == e) return;
  std::string list;
  for (size_t i = 0; i < extensions.size(); ++i) list += (i ? " or ." : ".") + extensions[i];
  throw UsageError(what + " '" + output + "': the output must be a " + list + " file");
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
  // Streamed in chunks: the same digest as hash_bytes of the whole file, in constant memory (a DEM
  // or a scan of some gigabytes is not read into memory just to name its source).
  uint64_t size = 0;
  const int fd = open_input_file(path, kMaxInputBytes, &size);
  std::unique_ptr<XXH64_state_t, decltype(&XXH64_freeState)> state(XXH64_createState(), XXH64_freeState);
  std::vector<uint8_t> chunk(size_t(1) << 20);
  uint64_t n = 0;
  try {
    if (!state || XXH64_reset(state.get(), 0) == XXH_ERROR) throw RuntimeError("hash_file_hex: no hash state");
    for (;;) {
      const ssize_t r = ::read(fd, chunk.data(), chunk.size());
      if (r < 0 && errno == EINTR) continue;
      if (r < 0)
        throw InputError(path, "byte " + std::to_string(n), std::string("read error: ") + std::strerror(errno));
      if (r == 0) break;
      n += uint64_t(r);
      if (n > kMaxInputBytes)
        throw InputError(path, "", "more than the limit of " + std::to_string(kMaxInputBytes) + " bytes");
      XXH64_update(state.get(), chunk.data(), size_t(r));
    }
  } catch (...) {
    ::close(fd);
    throw;
  }
  ::close(fd);
  return hash_hex(XXH64_digest(state.get()));
}

}  // namespace nytr
