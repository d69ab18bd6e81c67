add_library(nytr_intersect embree_scene.cpp)
add_library(nytr::intersect ALIAS nytr_intersect)
target_link_libraries(nytr_intersect PUBLIC nytr::core PRIVATE embree nytr::warnings)

nytr_add_test(intersect_test SOURCES intersect_test.cpp LIBS nytr::intersect)

# The heightmap intersector (heightmap.h): .nyh grids as Embree user geometry in an EmbreeScene.
add_library(nytr_intersect_heightmap heightmap.cpp)
add_library(nytr::intersect_heightmap ALIAS nytr_intersect_heightmap)
target_link_libraries(nytr_intersect_heightmap PUBLIC nytr::intersect nytr::format_heightmap nytr::core PRIVATE embree nytr::warnings)
nytr_hot_path(nytr_intersect_heightmap)
nytr_add_test(heightmap_intersect_test SOURCES heightmap_test.cpp LIBS nytr::intersect_heightmap)
if(NYTR_BUILD_BENCHMARKS)
  add_executable(heightmap_bench ${PROJECT_SOURCE_DIR}/benchmarks/heightmap_bench.cpp)
  target_link_libraries(heightmap_bench PRIVATE nytr::intersect_heightmap embree nytr::warnings)
  set_target_properties(heightmap_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
  nytr_hot_path(heightmap_bench)  # measures the intersector as the tools link it
endif()
