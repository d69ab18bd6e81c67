# nytr_integration_test(name SOURCES ... [LIBS ...]): a GoogleTest binary that runs the real tools.
# It gets tests/support/nytr_test.h, the paths of nytr-render and nytr-mesh, and builds after them.
function(nytr_integration_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  nytr_add_test(${name} SOURCES ${T_SOURCES} LIBS nytr::film nytr::format_geometry ${T_LIBS})
  if(NOT TARGET ${name})
    return()
  endif()
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(${name} PRIVATE
    NYTR_RENDER_BIN="$<TARGET_FILE:nytr-render>"
    NYTR_MESH_BIN="$<TARGET_FILE:nytr-mesh>"
    NYTR_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(${name} nytr-render nytr-mesh)
endfunction()
