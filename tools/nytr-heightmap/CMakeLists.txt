# nytr-heightmap: DEM / image / points -> .nyh. The library does the work; main.cpp only parses.
add_library(nytr_heightmap_tool heightmap_tool.cpp points.cpp)
add_library(nytr::heightmap_tool ALIAS nytr_heightmap_tool)
target_include_directories(nytr_heightmap_tool PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(nytr_heightmap_tool
  PUBLIC nytr::format_heightmap nytr::core
  PRIVATE GDAL::GDAL OpenImageIO::OpenImageIO CGAL::CGAL nlohmann_json::nlohmann_json nytr::warnings)

add_executable(nytr-heightmap main.cpp)
target_link_libraries(nytr-heightmap PRIVATE nytr_heightmap_tool CLI11::CLI11 nytr::warnings)
set_target_properties(nytr-heightmap PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

nytr_add_test(heightmap_tool_test SOURCES heightmap_tool_test.cpp LIBS nytr_heightmap_tool GDAL::GDAL OpenImageIO::OpenImageIO)
if(TARGET heightmap_tool_test)
  target_include_directories(heightmap_tool_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)  # tool_run.h
  add_dependencies(heightmap_tool_test nytr-heightmap)
  target_compile_definitions(heightmap_tool_test PRIVATE NYTR_HEIGHTMAP_EXE="$<TARGET_FILE:nytr-heightmap>")
endif()
