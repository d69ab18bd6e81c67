# Integrators: one folder each, registered in registry.cpp (README.md).
add_library(nytr_integrators registry.cpp filter.cpp splat.cpp pt/path_tracer.cpp bdpt/paths.cpp bdpt/bdpt.cpp
            lt/light_tracer.cpp whitted/whitted.cpp)
add_library(nytr::integrators ALIAS nytr_integrators)
target_include_directories(nytr_integrators PUBLIC ${PROJECT_SOURCE_DIR}/modules)
target_link_libraries(nytr_integrators PUBLIC nytr::world nytr::film nytr::sampling PRIVATE nytr::warnings)
nytr_hot_path(nytr_integrators)

nytr_add_test(integrators_test SOURCES integrators_test.cpp LIBS nytr::integrators nytr::chi2)
# Global illumination (issue 13): one folder each, adding its sources and tests to this library.
add_subdirectory(irrcache)
add_subdirectory(photon)
add_subdirectory(sppm)
