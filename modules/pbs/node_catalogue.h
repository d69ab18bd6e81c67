// pbs/node_catalogue.h — the shade-tree nodes as a tool's `--list nodes` / `--describe NODE`
// catalogue (core/catalogue.h); the text is the registry's (node.h).
#pragma once

#include "core/catalogue.h"

namespace nytr::pbs {

Catalogue node_catalogue();

}  // namespace nytr::pbs
