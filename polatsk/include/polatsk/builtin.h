// polatsk/builtin.h — tasks every polatsk-node links whatever tools it serves: the seed's remote sin()
// (benchmarks) and a pure busy task of a given length (cluster tests of placement and faults).
#pragma once

#include <cstdint>
#include <vector>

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

// Registers "polatsk.sin" and "polatsk.spin" (idempotent).
void register_builtin_tasks();
// The result "polatsk.spin" returns for `a` (tests compare against it).
std::vector<uint8_t> spin_result(const SpinArgs& a);

}  // namespace polatsk
