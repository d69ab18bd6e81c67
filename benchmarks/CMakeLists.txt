# Benchmarks that print figures (benchmarks/README.md); heightmap_bench lives with its module.
add_executable(shade_tree_bench shade_tree_bench.cpp)
target_link_libraries(shade_tree_bench PRIVATE nytr::world nytr::integrators nytr::sampling nytr::mesh_lib
                      nytr::warnings)
target_compile_definitions(shade_tree_bench PRIVATE NYTR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(shade_tree_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
nytr_hot_path(shade_tree_bench)
