add_library(nytr_render_tool render_tool.cpp geotiff.cpp)
target_include_directories(nytr_render_tool PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(nytr_render_tool PUBLIC nytr::render nytr::scene nytr::format_geometry
                      PRIVATE nytr::film nytr::format_heightmap nytr::intersect_heightmap nytr::effector nytr::imageio nytr::integrators
                      nytr::warnings)

add_executable(nytr-render main.cpp)
target_link_libraries(nytr-render PRIVATE nytr_render_tool nytr::integrators nytr::pbs polatsk::polatsk CLI11::CLI11 nytr::warnings)
set_target_properties(nytr-render PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
nytr_hot_path(nytr-render)
