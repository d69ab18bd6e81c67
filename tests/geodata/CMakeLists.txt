# Geodata end to end: the physical sky, GeoTIFF map output, the real DEM, pipelines/geodata.sh.
include(${PROJECT_SOURCE_DIR}/tests/support/nytr_test.cmake)
find_package(GDAL CONFIG QUIET)
if(NOT GDAL_FOUND)
  find_package(GDAL QUIET)
endif()

nytr_integration_test(geodata_sky_render_test SOURCES sky_render_test.cpp LIBS nytr::lights nytr::format_heightmap)
nytr_integration_test(geodata_geotiff_test SOURCES geotiff_test.cpp LIBS nytr::format_heightmap GDAL::GDAL)
nytr_integration_test(geodata_real_dem_test SOURCES real_dem_test.cpp LIBS nytr::format_heightmap)
if(TARGET geodata_real_dem_test)
  add_dependencies(geodata_real_dem_test nytr-heightmap nytr-info)
  target_compile_definitions(geodata_real_dem_test PRIVATE NYTR_HEIGHTMAP_BIN="$<TARGET_FILE:nytr-heightmap>"
                             NYTR_INFO_BIN="$<TARGET_FILE:nytr-info>")
endif()
add_test(NAME geodata.pipeline COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/geodata_pipeline_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin)
