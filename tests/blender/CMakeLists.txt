# Blender's compositor reads every EXR nytr writes (skipped where Blender is not installed).
add_test(NAME blender.exr COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/blender_exr_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(blender.exr PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 1800)
