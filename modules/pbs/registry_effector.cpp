// The effector nodes (DESIGN.md §2): artistic effects the effector compositor (nytr-effect)
// evaluates on top of light-integration results. The physical renderer never evaluates them.
#include "pbs/node.h"

namespace nytr::pbs {

std::vector<NodeSpec> effector_node_specs() { return {}; }

}  // namespace nytr::pbs
