// nytr-photons as a library: shoots a scene's global and caustic photon maps into a .nyp (tests and
// pipelines call it in-process; main() only parses).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace nytr::tools {

struct PhotonsCommand {
  std::string input;   // scene .json
  std::string output;  // .nyp
  std::optional<uint64_t> photons, caustic_photons;
  std::optional<int64_t> seed;
  bool irradiance = false;  // --irradiance: the precomputed irradiance records too
  std::vector<std::string> sets;
  int threads = 0;
  std::string cluster;  // --cluster HOST:PORT: the photon batches run on that polatsk cluster too
};

// Shoots and writes the maps; returns the exit code (errors are thrown). Logs counts, rays, time.
int run_photons(const PhotonsCommand& cmd);

}  // namespace nytr::tools
