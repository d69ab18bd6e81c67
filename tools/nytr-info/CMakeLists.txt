# nytr-info: describes intermediate files. The library does the work; main.cpp only parses.
add_library(nytr_info_tool info_tool.cpp info_gi.cpp)
target_include_directories(nytr_info_tool PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(nytr_info_tool PUBLIC nytr::core PRIVATE nytr::format_geometry nytr::format_heightmap nytr::format_photons nytr::format_irradiance nytr::film
                      nytr::warnings)

add_executable(nytr-info main.cpp)
target_link_libraries(nytr-info PRIVATE nytr_info_tool CLI11::CLI11 nytr::warnings)
set_target_properties(nytr-info PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

nytr_add_test(info_tool_test SOURCES info_tool_test.cpp LIBS nytr::format_geometry nytr::format_heightmap nytr_info_tool)
if(TARGET info_tool_test)
  target_include_directories(info_tool_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)  # tool_run.h
  add_dependencies(info_tool_test nytr-info)
  target_compile_definitions(info_tool_test PRIVATE NYTR_INFO_EXE="$<TARGET_FILE:nytr-info>"
                             NYTR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
nytr_add_test(info_gi_test SOURCES info_gi_test.cpp LIBS nytr_info_tool nytr::format_photons nytr::format_irradiance)
