# Integrators: one folder each, registered in registry.cpp.
add_library(nytr_integrators registry.cpp pt/path_tracer.cpp)
add_library(nytr::integrators ALIAS nytr_integrators)
target_include_directories(nytr_integrators PUBLIC ${PROJECT_SOURCE_DIR}/modules)
target_link_libraries(nytr_integrators PUBLIC nytr::world nytr::film nytr::sampling PRIVATE nytr::warnings)
nytr_hot_path(nytr_integrators)
# Global illumination (issue 13): one folder each, adding its sources and tests to this library.
add_subdirectory(irrcache)
add_subdirectory(photon)
