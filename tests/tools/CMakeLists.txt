# Tool tests: the real binaries on bad and good input (exit codes, messages, no output left behind).
include(${PROJECT_SOURCE_DIR}/tests/support/nytr_test.cmake)

nytr_integration_test(tools_render_errors_test SOURCES render_errors_test.cpp LIBS nlohmann_json::nlohmann_json)
nytr_integration_test(tools_quick_form_test SOURCES quick_form_test.cpp LIBS nlohmann_json::nlohmann_json)
if(TARGET tools_quick_form_test)
  target_compile_definitions(tools_quick_form_test PRIVATE NYTR_EFFECT_BIN="$<TARGET_FILE:nytr-effect>")
  add_dependencies(tools_quick_form_test nytr-effect)
endif()
