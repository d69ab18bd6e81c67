// polatsk/builtin.h — tasks every polatsk-node links whatever tools it serves: the seed's remote sin()
// (benchmarks), a pure busy task of a given length (cluster tests of placement and faults) and a task
// that reads a blob (cluster tests of the blob cache).
#pragma once

#include <cstdint>
#include <vector>

#include "polatsk/blob.h"

namespace polatsk {

// Argument record of "polatsk.sin" (fine): result = x after `rounds` iterations of x = sin(x) + 0.5.
struct SinArgs {
  double x = 0;
  uint32_t rounds = 1;
};
// Argument record of "polatsk.spin" (coarse): busy for `micros` microseconds of this thread's time,
// result = a 64-bit mix of (seed, task size) that does not depend on the time taken.
struct SpinArgs {
  uint64_t seed = 0;
  uint32_t micros = 0;
  uint32_t bytes = 8;  // result size (8..65536): a pseudo-random byte string of the seed
};

// Argument record of "polatsk.blob" (coarse): holds blob `blob` (fetched from the client on a node)
// for `millis` milliseconds of sleep, then returns the 64-bit hash of its bytes mixed with `seed`.
// Cluster tests of the node's blob cache (eviction, a blob in use, re-fetch).
struct BlobArgs {
  BlobId blob;
  uint64_t seed = 0;
  uint32_t millis = 0;
};

// Registers "polatsk.sin", "polatsk.spin" and "polatsk.blob" (idempotent).
void register_builtin_tasks();
// The result "polatsk.spin" returns for `a` (tests compare against it).
std::vector<uint8_t> spin_result(const SpinArgs& a);

}  // namespace polatsk
