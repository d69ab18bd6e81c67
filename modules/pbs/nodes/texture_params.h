// pbs/nodes/texture_params.h — parameters several texture nodes share, parsed the same way.
#pragma once

#include <string>
#include <vector>

#include "pbs/graph.h"

namespace nytr::pbs {

// `coordinates` of the procedural patterns (checker, grid, value_noise, fractal_noise), in the
// order of Coordinates.
inline const std::vector<std::string> kCoordinateNames = {"uv", "world", "object"};

// The op mode of elevation, slope and aspect: the `up` axis (0 x, 1 y, 2 z) in bits 0-1, bit 2 set
// for world `space`. Aspect needs a north, so it refuses up = x.
inline uint8_t up_axis_mode(TextureCompiler& c, const Node& t, bool aspect) {
  int axis = c.choice(t, "up", {"x", "y", "z"});
  if (aspect && axis == 0)
    throw InputError(c.graph().file, c.where(t) + "/up", "aspect needs up = z (north +y) or up = y (north -z)");
  return uint8_t(axis | (c.choice(t, "space", {"object", "world"}) ? 4 : 0));
}

}  // namespace nytr::pbs
