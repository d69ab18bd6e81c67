// integrators/indirect.h — the indirect-light slot of the path tracer (integrator setting
// `indirect`): what happens at a path vertex once its direct light has been estimated.
//
// "path" (the default, and today the only module) continues the path by BSDF sampling: no object,
// no call. A module that answers from a precomputed estimate (a photon map's density estimate, an
// irradiance cache) implements Indirect: at each vertex it may end the path, returning the indirect
// light leaving the vertex towards wo; the path tracer adds it with the path's throughput and stops.
// Its data comes from the integrator's preparation passes (integrator.h PreparationPass). It must be
// a pure function of its arguments and that data (deterministic images).
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "core/math.h"

namespace nytr::world {
struct World;
struct SurfaceInteraction;
}  // namespace nytr::world
namespace nytr::pbs {
class BSDF;
}
namespace nytr::scene {
class Params;
}

namespace nytr::integrators {

class Indirect {
 public:
  virtual ~Indirect() = default;
  // At the vertex `si` (BSDF `bsdf`, seen from wo) after `depth` bounces: true to end the path
  // with *L the indirect light leaving towards wo (not yet multiplied by the throughput).
  virtual bool terminate(const world::World& world, const world::SurfaceInteraction& si, const pbs::BSDF& bsdf,
                         const Vec3& wo, int depth, Color* L) const = 0;
};

struct IndirectInfo {
  std::string name, doc;
  // Null result: the path continues (the "path" module).
  std::function<std::unique_ptr<Indirect>(const scene::Params& settings)> make;
};
const std::vector<IndirectInfo>& indirect_modules();

}  // namespace nytr::integrators
