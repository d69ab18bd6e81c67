# The effector end to end: the Whitted tracer on analytic scenes (in-process), path A on the bundled
# soda can through the real nytr-effect, bad input, and pipelines/path-a.sh.
include(${PROJECT_SOURCE_DIR}/tests/support/nytr_test.cmake)

nytr_integration_test(effector_whitted_test SOURCES whitted_test.cpp LIBS nytr::effector nytr::scene)
nytr_integration_test(effector_path_a_test SOURCES path_a_test.cpp LIBS nlohmann_json::nlohmann_json)
if(TARGET effector_path_a_test)
  target_compile_definitions(effector_path_a_test PRIVATE NYTR_EFFECT_BIN="$<TARGET_FILE:nytr-effect>"
                                                         NYTR_IRRADIANCE_BIN="$<TARGET_FILE:nytr-irradiance>")
  add_dependencies(effector_path_a_test nytr-effect nytr-irradiance)
endif()
add_test(NAME pipelines.path_a COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/path_a_pipeline_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin)
add_test(NAME pipelines.path_c COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/path_c_pipeline_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin)
add_test(NAME pipelines.gi_live COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/gi_live_pipeline_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin)
