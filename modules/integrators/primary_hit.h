// integrators/primary_hit.h — a camera sample's data channels (film::SampleRecord: depth, position,
// normal, object and material ids, coverage) from the first surface its ray meets; every integrator
// that traces camera rays fills them the same way. Internal to the integrators module.
#pragma once

#include "film/film.h"
#include "world/world.h"

namespace nytr::integrators {

inline void record_primary_hit(const world::World& w, const world::SurfaceInteraction& si, film::SampleRecord& rec) {
  rec.hit = true;
  rec.alpha = 1.f;
  rec.depth = w.camera.depth_of(si.P);
  rec.P = si.P;
  rec.N = si.N;
  rec.object_id = si.object_id;
  rec.material_id = si.material_id;
}

}  // namespace nytr::integrators
