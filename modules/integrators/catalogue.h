// integrators/catalogue.h — the integrators as a tool's `--list integrators` / `--describe NAME`
// catalogue (core/catalogue.h); the text is the registry's (integrator.h).
#pragma once

#include "core/catalogue.h"

namespace nytr::integrators {

Catalogue integrator_catalogue();

}  // namespace nytr::integrators
