# Geodata end to end: the physical sky, GeoTIFF map output, the real DEM, pipelines/geodata.sh.
include(${PROJECT_SOURCE_DIR}/tests/support/nytr_test.cmake)
find_package(GDAL CONFIG QUIET)
if(NOT GDAL_FOUND)
  find_package(GDAL QUIET)
endif()

nytr_integration_test(geodata_sky_render_test SOURCES sky_render_test.cpp LIBS nytr::lights nytr::format_heightmap)
nytr_integration_test(geodata_geotiff_test SOURCES geotiff_test.cpp LIBS nytr::format_heightmap GDAL::GDAL)
