# Tool tests: the real binaries on bad and good input (exit codes, messages, no output left behind).
include(${PROJECT_SOURCE_DIR}/tests/support/nytr_test.cmake)

nytr_integration_test(tools_render_errors_test SOURCES render_errors_test.cpp LIBS nlohmann_json::nlohmann_json)
