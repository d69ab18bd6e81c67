# The .nyh height-grid file (SPEC.md): reader, writer and tests.
add_library(nytr_format_heightmap nyh.cpp)
add_library(nytr::format_heightmap ALIAS nytr_format_heightmap)
target_include_directories(nytr_format_heightmap PUBLIC ${PROJECT_SOURCE_DIR}/formats)
target_link_libraries(nytr_format_heightmap PUBLIC nytr::core PRIVATE nytr::format_common nlohmann_json::nlohmann_json nytr::warnings)

nytr_add_test(nyh_test SOURCES nyh_test.cpp LIBS nytr::format_heightmap)
nytr_add_fuzzer(nyh_fuzz SOURCES nyh_fuzz.cpp LIBS nytr::format_heightmap)
