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
  app.add_option("input", cmd.input, "Scene file (.json)");
  app.add_option("-o,--output", cmd.output, "Output photon map (.nyp)");
  app.add_option("--photons", cmd.photons, "Photons to store in the global map (200000)")
      ->check(CLI::Range(int64_t(1), int64_t(1) << 30));
  app.add_option("--caustic-photons", cmd.caustic_photons, "Photons to store in the caustic map (100000; 0: none)")
      ->check(CLI::Range(int64_t(0), int64_t(1) << 30));
  app.add_option("--seed", cmd.seed, "Sampler seed (the scene's by default)")->check(CLI::NonNegativeNumber);
  app.add_flag("--irradiance", cmd.irradiance,
               "Also store Christensen's precomputed irradiance records, made with the settings of the scene's "
               "photon_map integrator block (irradiance_stride, k, max_radius, density_filter; their defaults "
               "otherwise): photon_map with precomputed_irradiance reads them instead of computing them");
  polatsk::add_cluster_options(app, cmd.cluster);
  return nytr::run_tool("nytr-photons", app, argc, argv, common, [&]() -> int {
    if (cmd.input.empty()) throw nytr::UsageError("no input given (a scene .json); see --help");
    if (cmd.output.empty()) throw nytr::UsageError("no output given (-o PHOTONS.nyp)");
    cmd.sets = common.sets;
    cmd.threads = common.threads;
    return nytr::tools::run_photons(cmd);
  });
}
