#include "core/error.h"
#include "integrators/integrator.h"
#include "integrators/irrcache/irradiance_cache.h"
#include "integrators/photon/photon_map.h"
#include "integrators/pt/path_tracer.h"

namespace nytr::integrators {

const std::vector<IntegratorInfo>& integrator_registry() {
  static const std::vector<IntegratorInfo> registry = {
      {"pt",
       "unidirectional path tracing with next-event estimation, multiple importance sampling of BSDF and "
       "light samples (power heuristic) and Russian roulette",
       [](const world::World& w) { return std::make_unique<PathTracer>(w); }},
      {"irrcache",
       "irradiance caching (Ward 1988, gradients of Ward & Heckbert 1992): direct light by light sampling, "
       "diffuse indirect light from integrator.indirect.file (a .nyi) or baked before the image, glossy and "
       "specular lobes by recursion",
       [](const world::World& w) { return std::make_unique<irrcache::IrradianceCacheIntegrator>(w); }},
      {"photon_map",
       "photon mapping (Jensen 1996): direct light by light sampling, caustics from the caustic map, indirect "
       "diffuse light by final gathering over the global map (integrator.photons: a .nyp, or shot before the "
       "image), glossy and specular lobes by recursion",
       [](const world::World& w) { return std::make_unique<photon::PhotonMapIntegrator>(w); }},
  };
  return registry;
}

std::string integrator_names() {
  std::string s;
  for (const IntegratorInfo& i : integrator_registry()) s += (s.empty() ? "" : ", ") + i.name;
  return s;
}

std::unique_ptr<Integrator> make_integrator(const std::string& name, const world::World& world) {
  for (const IntegratorInfo& i : integrator_registry())
    if (i.name == name) return i.make(world);
  throw UsageError("unknown integrator '" + name + "'; valid integrators: " + integrator_names());
}

}  // namespace nytr::integrators
