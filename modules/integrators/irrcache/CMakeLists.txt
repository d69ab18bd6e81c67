# The irradiance cache (README.md): records, octree, baking passes as polatsk tasks, and the
# "irrcache" integrator. Part of the integrators library (its registry names it).
target_sources(nytr_integrators PRIVATE irradiance_cache.cpp)
target_link_libraries(nytr_integrators PUBLIC nytr::format_irradiance PRIVATE polatsk::polatsk nytr::scene nytr::scene_remote)

nytr_add_test(irrcache_test SOURCES irrcache_test.cpp LIBS nytr::integrators nytr::format_irradiance nytr::film)
if(TARGET irrcache_test)
  target_include_directories(irrcache_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(irrcache_test PRIVATE NYTR_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  target_link_libraries(irrcache_test PRIVATE nytr::format_geometry nytr::scene)
endif()
