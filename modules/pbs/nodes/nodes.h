// pbs/nodes/nodes.h — the physical nodes, one line each, in the order `--list nodes` prints them.
//
// Registering a node is one line here: X(name) declares `NodeSpec name_node()`, defined in
// nodes/name.cpp, and puts its entry into the registry (registry.cpp). README.md has the recipe.
#pragma once

#include "pbs/node.h"

#define NYTR_PHYSICAL_NODES(X) \
  X(constant)                  \
  X(image_texture)             \
  X(checker)                   \
  X(grid)                      \
  X(value_noise)               \
  X(fractal_noise)             \
  X(blend)                     \
  X(math)                      \
  X(ramp)                      \
  X(separate)                  \
  X(uv)                        \
  X(position)                  \
  X(normal)                    \
  X(object_id)                 \
  X(elevation)                 \
  X(slope)                     \
  X(aspect)                    \
  X(facing_ratio)              \
  X(lambert)                   \
  X(phong)                     \
  X(mirror)                    \
  X(dielectric)                \
  X(conductor)                 \
  X(rough_conductor)           \
  X(rough_dielectric)          \
  X(lafortune)                 \
  X(emission)                  \
  X(normal_map)                \
  X(bump)                      \
  X(add)                       \
  X(mix)

namespace nytr::pbs {

#define NYTR_DECLARE_NODE(name) NodeSpec name##_node();
NYTR_PHYSICAL_NODES(NYTR_DECLARE_NODE)
#undef NYTR_DECLARE_NODE

}  // namespace nytr::pbs
