# One file per physical node (nodes/NAME.cpp, registered in nodes/nodes.h), globbed: a new node
# needs no edit here.
file(GLOB NYTR_PBS_NODES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/nodes/*.cpp)
add_library(nytr_pbs registry.cpp registry_effector.cpp graph.cpp material.cpp texture.cpp bsdf.cpp
            lobes/conductor.cpp lobes/microfacet.cpp lobes/lafortune.cpp ${NYTR_PBS_NODES})
add_library(nytr::pbs ALIAS nytr_pbs)
target_link_libraries(nytr_pbs PUBLIC nytr::core nytr::sampling nytr::imageio nlohmann_json::nlohmann_json
                      PRIVATE nytr::warnings)

nytr_add_test(pbs_test SOURCES bsdf_test.cpp graph_test.cpp texture_test.cpp lobes/lobes_test.cpp
              LIBS nytr::pbs nytr::chi2 OpenImageIO::OpenImageIO)
nytr_hot_path(nytr_pbs)
