add_library(nytr_idiff_tool idiff_tool.cpp)
target_include_directories(nytr_idiff_tool PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(nytr_idiff_tool PUBLIC nytr::film PRIVATE nytr::warnings)

add_executable(nytr-idiff main.cpp)
target_link_libraries(nytr-idiff PRIVATE nytr_idiff_tool CLI11::CLI11 nytr::warnings)
set_target_properties(nytr-idiff PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# Only the libraries it calls: it never writes a PNG, so OpenImageIO (and its hundreds of
# dependencies, a second of start-up on a busy machine) is not loaded.
target_link_options(nytr-idiff PRIVATE -Wl,--as-needed)

nytr_add_test(nytr_idiff_test SOURCES idiff_test.cpp LIBS nytr_idiff_tool)
if(TARGET nytr_idiff_test)
  target_include_directories(nytr_idiff_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)  # tool_run.h
  # The test runs the binary and reads the stored reference output.
  add_dependencies(nytr_idiff_test nytr-idiff)
  target_compile_definitions(nytr_idiff_test PRIVATE
    NYTR_IDIFF_BINARY="$<TARGET_FILE:nytr-idiff>" NYTR_IDIFF_REF_DIR="${CMAKE_CURRENT_SOURCE_DIR}/ref")
endif()
