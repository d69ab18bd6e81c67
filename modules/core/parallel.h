// core/parallel.h — a parallel loop over fixed chunks of an index range, for in-process passes over
// image rows (no tasks, no results to merge: polatsk's task model would only add copies here). It
// runs on TBB, in an arena of the requested size, beside the process's other TBB work (polatsk's
// local pool) instead of starting threads of its own.
//
// Determinism: the output is the same bits for any thread count when
// * the chunks are [k*chunk, (k+1)*chunk) whatever the thread count (never TBB's own split);
// * a body computes every index from its inputs alone: no accumulator carried from one chunk to
//   the next, no state per thread, no reduction in schedule order, no cursor that assumes a thread
//   takes its chunks in increasing order (TBB steals: a lower chunk may run after a higher one);
// * every chunk runs in the caller's floating-point environment. This one is not obvious. Embree's
//   rtcCommitScene sets flush-to-zero and denormals-are-zero (MXCSR FTZ|DAZ) on the committing
//   thread while its BVH build runs on TBB, so TBB's implicit arena, first used there, captures
//   FTZ|DAZ and runs every later task in it with denormals flushed — on a worker and on the calling
//   thread alike — while code outside a task does not flush (measured with Embree 3.13.5 and
//   oneTBB 2021.8: after rtcCommitScene, 1e-39f * 1 is 1e-39 on the main thread and 0 in a
//   tbb::parallel_for task). So a pass on the implicit arena flushes denormals when TBB runs it and
//   not when the caller runs it alone (one thread), and gives different pixels for 1 and for 2+
//   threads wherever the filter's exp() weights or the effects' pow() tails fall into the denormal
//   range: the likely cause of the 527 pixels seen when these passes were first tried on TBB (the
//   bodies themselves hold nothing that depends on the split). Hence an explicit arena made by the
//   caller, which captures the caller's environment, and the caller's MXCSR set in each chunk.
// The passes that use it — the outline's edge mask and coverage (effector/outline.cpp), path C's
// effects (effector/cached.cpp, which finds its place in the sorted replacements anew at each
// chunk) and the à-trous filter (effector/filter.cpp: one iterate read, the next written) — follow
// this; tests/effector/path_a_test.cpp checks path C cached, filtered and live over 1, 2 and 3
// threads, core_test the chunks and the floating-point environment.
#pragma once

#include <functional>

namespace nytr {

// Runs body(begin, end) over [0, count) in chunks of `chunk` indices on at most `threads` threads
// (0: all cores), the calling thread included; with one thread (or one chunk) every chunk runs on
// the calling thread, in order. Every chunk sees the caller's floating-point environment. An
// exception thrown by a body cancels the chunks not yet started and is rethrown to the caller once
// the running ones have finished (the process does not terminate).
void parallel_chunks(int count, int chunk, int threads, const std::function<void(int, int)>& body);

}  // namespace nytr
