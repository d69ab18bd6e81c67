# Photon maps (README.md): shooting as photons.batch polatsk tasks, the density estimate, and the
# "photon_map" integrator. Part of the integrators library (its registry names it).
target_sources(nytr_integrators PRIVATE photon_map.cpp)
target_link_libraries(nytr_integrators PUBLIC nytr::format_photons)

nytr_add_test(photon_test SOURCES photon_test.cpp LIBS nytr::integrators nytr::format_photons nytr::film)
if(TARGET photon_test)
  target_include_directories(photon_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(photon_test PRIVATE NYTR_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(photon_test PRIVATE nytr::format_geometry nytr::scene)
endif()
