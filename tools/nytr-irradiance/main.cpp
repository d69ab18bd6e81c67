// nytr-irradiance: bakes a scene's irradiance cache (.nyi) for nytr-render's irrcache integrator.
// See modules/integrators/irrcache/README.md and formats/irradiance/SPEC.md.
#include <CLI/CLI.hpp>

#include "core/error.h"
#include "core/tool.h"
#include "irradiance_tool.h"
#include "polatsk/cli.h"

int main(int argc, char** argv) {
  CLI::App app{"nytr-irradiance: bakes the irradiance cache of a scene (.json) into a .nyi file"};
  nytr::CommonOptions common;
  nytr::add_common_options(app, common);
  nytr::tools::IrradianceCommand cmd;
  app.add_option("input", cmd.input, "Scene file (.json)");
  app.add_option("-o,--output", cmd.output, "Output irradiance cache (.nyi)");
  app.add_option("--size", cmd.size, "Image size WxH the records are placed over (default: the scene's film)");
  app.add_option("--accuracy", cmd.accuracy, "Ward's a (integrator.indirect.accuracy, 0.25): smaller, more records")
      ->check(CLI::Range(0.01, 4.0));
  app.add_option("--theta-samples", cmd.theta_samples, "Hemisphere strata in theta (M; pi M in phi), 16")
      ->check(CLI::Range(2, 256));
  app.add_option("--estimator-samples", cmd.estimator_samples, "Paths per gather ray, 1")->check(CLI::Range(1, 4096));
  app.add_option("--estimator", cmd.estimator,
                 "Terminal estimator of the gather rays: path (path tracing) or photons (final gathering over a "
                 "photon map; shot before the records unless --photons names one)")
      ->check(CLI::IsMember({"path", "photons"}));
  app.add_option("--photons", cmd.photons,
                 "A .nyp made by nytr-photons for this scene: final gathering over its global map (refused, exit 3, "
                 "for another scene)");
  polatsk::add_cluster_options(app, cmd.cluster);
  return nytr::run_tool("nytr-irradiance", app, argc, argv, common, [&]() -> int {
    if (cmd.input.empty()) throw nytr::UsageError("no input given (a scene .json); see --help");
    if (cmd.output.empty()) throw nytr::UsageError("no output given (-o CACHE.nyi)");
    cmd.sets = common.sets;
    cmd.threads = common.threads;
    return nytr::tools::run_irradiance(cmd);
  });
}
