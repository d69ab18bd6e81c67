# Whole-renderer tests through the real nytr-render: determinism, output-channel identities, a
# statistical comparison with a converged reference (regenerate it with make_reference.sh), and the
# registry listings.
include(${PROJECT_SOURCE_DIR}/tests/support/nytr_test.cmake)

nytr_integration_test(render_determinism_test SOURCES determinism_test.cpp)
nytr_integration_test(render_channels_test SOURCES channels_test.cpp)
nytr_integration_test(render_cornell_reference_test SOURCES cornell_reference_test.cpp LIBS nytr::integrators)
nytr_integration_test(render_registry_test SOURCES registry_test.cpp LIBS nytr::pbs nytr::integrators)
nytr_integration_test(render_heightmap_test SOURCES heightmap_render_test.cpp LIBS nytr::intersect_heightmap nytr::format_heightmap)
nytr_integration_test(render_ortho_camera_test SOURCES ortho_camera_test.cpp)
nytr_integration_test(render_texture_filter_test SOURCES texture_filter_test.cpp LIBS OpenImageIO::OpenImageIO)
nytr_integration_test(render_terrain_texture_test SOURCES terrain_texture_test.cpp LIBS nytr::format_heightmap OpenImageIO::OpenImageIO)
nytr_integration_test(render_breakdown_test SOURCES breakdown_test.cpp)
nytr_integration_test(render_light_query_test SOURCES light_query_test.cpp LIBS nytr::integrators nytr::world nytr::scene)
nytr_integration_test(render_bdpt_test SOURCES bdpt_test.cpp)
nytr_integration_test(render_bdpt_mis_test SOURCES bdpt_mis_test.cpp LIBS nytr::integrators nytr::world nytr::scene)
nytr_integration_test(render_prepare_test SOURCES prepare_test.cpp LIBS nytr::render nytr::integrators nytr::world nytr::scene)
