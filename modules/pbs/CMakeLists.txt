add_library(nytr_pbs registry.cpp registry_effector.cpp graph.cpp material.cpp texture.cpp bsdf.cpp
            lobes/conductor.cpp lobes/microfacet.cpp lobes/lafortune.cpp)
add_library(nytr::pbs ALIAS nytr_pbs)
target_link_libraries(nytr_pbs PUBLIC nytr::core nytr::sampling nlohmann_json::nlohmann_json
                      PRIVATE nytr::imageio nytr::warnings)

nytr_add_test(pbs_test SOURCES bsdf_test.cpp graph_test.cpp texture_test.cpp lobes/lobes_test.cpp
              LIBS nytr::pbs nytr::chi2 OpenImageIO::OpenImageIO)
nytr_hot_path(nytr_pbs)
