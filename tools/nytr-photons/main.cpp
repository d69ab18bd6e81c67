// nytr-photons: shoots a scene's global and caustic photon maps (.nyp) for nytr-render's photon_map
// integrator. See modules/integrators/photon/README.md and formats/photons/SPEC.md.
#include <CLI/CLI.hpp>

#include "core/error.h"
#include "core/tool.h"
#include "photons_tool.h"
#include "polatsk/cli.h"

int main(int argc, char** argv) {
  CLI::App app{"nytr-photons: shoots the photon maps of a scene (.json) into a .nyp file"};
  nytr::CommonOptions common;
  nytr::add_common_options(app, common);
  nytr::tools::PhotonsCommand cmd;
  int64_t photons = -1, caustic = -1, seed = -1;
  app.add_option("input", cmd.input, "Scene file (.json)");
  app.add_option("-o,--output", cmd.output, "Output photon map (.nyp)");
  app.add_option("--photons", photons, "Photons to store in the global map (200000)")
      ->check(CLI::Range(int64_t(1), int64_t(1) << 30));
  app.add_option("--caustic-photons", caustic, "Photons to store in the caustic map (100000; 0: none)")
      ->check(CLI::Range(int64_t(0), int64_t(1) << 30));
  app.add_option("--seed", seed, "Sampler seed (the scene's by default)")->check(CLI::NonNegativeNumber);
  polatsk::add_cluster_options(app, cmd.cluster);
  return nytr::run_tool("nytr-photons", app, argc, argv, common, [&]() -> int {
    if (cmd.input.empty()) throw nytr::UsageError("no input given (a scene .json); see --help");
    if (cmd.output.empty()) throw nytr::UsageError("no output given (-o PHOTONS.nyp)");
    if (photons >= 0) cmd.photons = uint64_t(photons);
    if (caustic >= 0) cmd.caustic_photons = uint64_t(caustic);
    if (seed >= 0) cmd.seed = seed;
    cmd.sets = common.sets;
    cmd.threads = common.threads;
    return nytr::tools::run_photons(cmd);
  });
}
