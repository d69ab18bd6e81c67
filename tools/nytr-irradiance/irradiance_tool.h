// nytr-irradiance as a library: bakes a scene's irradiance cache into a .nyi (tests and pipelines
// call it in-process; main() only parses).
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace nytr::tools {

struct IrradianceCommand {
  std::string input;                // scene .json
  std::string output;               // .nyi
  std::optional<std::string> size;  // "WxH": the view the records are placed over
  std::optional<float> accuracy;
  std::optional<int> theta_samples, estimator_samples;
  std::optional<std::string> estimator;  // --estimator path|photons
  std::optional<std::string> photons;    // --photons P.nyp: final gathering over its global map
  std::vector<std::string> sets;
  int threads = 0;
  std::string cluster;  // --cluster HOST:PORT: the record tasks run on that polatsk cluster too
};

// Bakes and writes the cache; returns the exit code (errors are thrown). Logs records, rays, time.
int run_irradiance(const IrradianceCommand& cmd);

}  // namespace nytr::tools
