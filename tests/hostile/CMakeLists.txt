# The hostile-input suite (README.md): the real tools on bad, careless and hostile input. A
# sanitizer build runs the same script on its own tools: NYTR_HOSTILE_BUILD_DIR=build-asan run.sh.
add_test(NAME hostile COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run.sh ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(hostile PROPERTIES TIMEOUT 900 LABELS hostile)
