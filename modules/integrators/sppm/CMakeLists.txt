# Stochastic progressive photon mapping (README.md): the "sppm" integrator. Part of the integrators
# library (its registry names it).
target_sources(nytr_integrators PRIVATE sppm.cpp)

nytr_add_test(sppm_test SOURCES sppm_test.cpp LIBS nytr::integrators nytr::render nytr::film)
if(TARGET sppm_test)
  target_include_directories(sppm_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(sppm_test PRIVATE NYTR_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(sppm_test PRIVATE nytr::format_geometry nytr::scene)
endif()
