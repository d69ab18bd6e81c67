// core/file.h — safe output and plain input helpers.
//
// AtomicOutput writes to a temporary name beside the target and renames it into place on commit(),
// so a failed or interrupted run never leaves a truncated file under the real name (DESIGN.md §7).
//
// Temporaries are named ".nytr-HOST-PID-N-STEM.EXT" (HOST: 8 hex digits of the host name's hash),
// never longer than NAME_MAX. Every live temporary is listed in a signal-safe table: SIGINT, SIGTERM
// and SIGHUP remove them before the process dies (install_signal_cleanup), and the next AtomicOutput
// in a directory removes those a crashed process of the same host left (its PID no longer runs).
//
// Inputs: every reader opens its file through open_input_file / check_input_file, which refuse what
// is not a regular file (a directory, a FIFO, /dev/zero, a socket) and files above a size cap, so no
// reader blocks or reads without end. check_output_not_input refuses an output that is an input (the
// same file through a hard link or a symbolic link included) before anything is written.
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
  // rename temp -> target (throws OutputError). Throws RuntimeError, removing the temporary, when
  // SIGINT or SIGTERM arrived after this output was created (note_interrupt_signal): an interrupted
  // final write is not completed under the real name.
  void commit();

 private:
  std::string target_, temp_;
  bool committed_ = false;
  int slot_ = -1;            // index in the signal-safe table of temporaries, -1 if none
  unsigned interrupts_ = 0;  // note_interrupt_signal count when created
};

// The default cap of check_input_file and read_file_bytes: 16 GiB.
inline constexpr uint64_t kMaxInputBytes = uint64_t(16) << 30;

// Throws InputError naming `path` unless it is a regular file (after symbolic links) of at most
// `max_bytes`; returns its size. Never blocks (a FIFO is refused, not opened).
uint64_t check_input_file(const std::string& path, uint64_t max_bytes = kMaxInputBytes);
// Opens `path` for reading (O_RDONLY | O_CLOEXEC) after the same checks, made on the open file so a
// file swapped in between cannot pass; returns the descriptor (the caller closes it) and its size.
int open_input_file(const std::string& path, uint64_t max_bytes, uint64_t* size);

// Whole file as bytes; throws InputError naming the file when it cannot be read, is not a regular
// file or is larger than `max_bytes`.
std::vector<uint8_t> read_file_bytes(const std::string& path, uint64_t max_bytes = kMaxInputBytes);
std::string read_file_text(const std::string& path, uint64_t max_bytes = kMaxInputBytes);

// Throws UsageError when `output` names the same file as any of `inputs` (same device and inode:
// the same path, a hard link, a symbolic link to it) — writing it would destroy the input. Inputs
// that do not exist and an output that does not exist yet pass; empty names are skipped.
void check_output_not_input(const std::string& output, const std::vector<std::string>& inputs);
// Throws UsageError unless `output`'s extension (case-insensitive) is one of `extensions` (without
// dots); `what` names the option in the message ("-o").
void check_output_extension(const std::string& output, const std::vector<std::string>& extensions,
                            const std::string& what = "-o");

// Removes every live AtomicOutput temporary now. Async-signal-safe (unlink only).
void remove_temporaries_now() noexcept;
// Records that SIGINT/SIGTERM arrived (async-signal-safe); AtomicOutput::commit refuses to complete
// an output created before it. polatsk's interrupt handler calls it too.
void note_interrupt_signal() noexcept;
// Installs handlers for SIGINT, SIGTERM and SIGHUP that remove the temporaries and then die of the
// signal the default way. A handler installed later (polatsk::InterruptGuard) takes precedence and
// restores this one when it ends. run_tool calls it.
void install_signal_cleanup();
// Removes temporaries in `dir` left by processes of this host that no longer run; returns how many.
int remove_stale_temporaries(const std::string& dir);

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
