#include "core/parallel.h"

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <optional>

#if defined(__SSE__)
#include <xmmintrin.h>
#endif

namespace nytr {

namespace {

// The control bits of the caller's SSE control and status register (rounding, FTZ, DAZ, exception
// masks; not the sticky status flags, bits 0-5) for the time of one chunk, restored after it
// (parallel.h: the arena captures them too; this keeps the guarantee whatever TBB's rules for
// capturing them are).
class CallerFloatingPoint {
 public:
#if defined(__SSE__)
  static constexpr unsigned kFlags = 0x3f;
  explicit CallerFloatingPoint(unsigned control) : before_(_mm_getcsr() & ~kFlags), control_(control) {
    if (before_ != control_) _mm_setcsr((_mm_getcsr() & kFlags) | control_);
  }
  ~CallerFloatingPoint() {
    if (before_ != control_) _mm_setcsr((_mm_getcsr() & kFlags) | before_);
  }
  static unsigned current() { return _mm_getcsr() & ~kFlags; }

 private:
  unsigned before_, control_;
#else
  explicit CallerFloatingPoint(unsigned) {}
  static unsigned current() { return 0; }
#endif
};

}  // namespace

void parallel_chunks(int count, int chunk, int threads, const std::function<void(int, int)>& body) {
  if (count <= 0) return;
  chunk = std::max(1, chunk);
  const int chunks = (count + chunk - 1) / chunk;
  const int workers = std::min(threads > 0 ? threads : tbb::info::default_concurrency(), chunks);
  auto run = [&](int c) { body(c * chunk, std::min(count, (c + 1) * chunk)); };
  if (workers <= 1) {
    for (int c = 0; c < chunks; ++c) run(c);
    return;
  }
  const unsigned csr = CallerFloatingPoint::current();
  // More threads than cores were asked for: allowed for this loop (as polatsk's local pool does),
  // without TBB's warning on stderr.
  std::optional<tbb::global_control> oversubscribe;
  if (workers > tbb::info::default_concurrency())
    oversubscribe.emplace(tbb::global_control::max_allowed_parallelism, size_t(workers));
  tbb::task_arena arena(workers);
  arena.execute([&] {
    // One chunk per task (grain 1, simple_partitioner): the chunks are the caller's, not TBB's.
    tbb::parallel_for(
        tbb::blocked_range<int>(0, chunks, 1),
        [&](const tbb::blocked_range<int>& r) {
          CallerFloatingPoint fp(csr);
          for (int c = r.begin(); c < r.end(); ++c) run(c);
        },
        tbb::simple_partitioner());
  });
}

}  // namespace nytr
