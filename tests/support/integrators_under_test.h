// tests/support/integrators_under_test.h — the integrators the analytic and reference tests run
// over: every unbiased one of the registry, and lt, which converges on scenes whose camera sees no
// delta lobe (the scenes of those tests are such scenes). A new integrator is tested by its
// registry entry alone.
#pragma once

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "integrators/integrator.h"

namespace nytr::test {

inline std::vector<std::string> converging_integrators() {
  std::vector<std::string> names;
  for (const auto& i : integrators::integrator_registry())
    if (i.unbiased || i.name == "lt") names.push_back(i.name);
  return names;
}

// The test name suffix: the integrator's name.
inline std::string integrator_param_name(const ::testing::TestParamInfo<std::string>& i) { return i.param; }

}  // namespace nytr::test
