// core/parallel.h — a plain parallel loop for in-process passes over image rows (no tasks, no
// pool): frame-sized post-processing that polatsk's task model would only add copies to.
#pragma once

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace nytr {

// Runs body(begin, end) over [0, count) in chunks of `chunk` on `threads` threads (0: all cores),
// the calling thread included. Chunks must be independent, so the result cannot depend on which
// thread ran which. An exception thrown by a body stops the chunks not yet started and is rethrown
// to the caller once every thread has finished (the process does not terminate).
template <class Body>
void parallel_chunks(int count, int chunk, int threads, const Body& body) {
  const int cores = int(std::max(1u, std::thread::hardware_concurrency()));
  const int chunks = (count + chunk - 1) / std::max(1, chunk);
  const int workers = std::max(1, std::min(threads > 0 ? threads : cores, chunks));
  std::atomic<int> next{0};
  std::exception_ptr error;
  std::mutex error_mutex;
  auto work = [&] {
    try {
      for (int b; (b = next.fetch_add(chunk)) < count;) body(b, std::min(count, b + chunk));
    } catch (...) {
      next.store(count);  // no further chunks start
      std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception();
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < workers; ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

}  // namespace nytr
