# The runtime scene (world) and the renderer driver that runs integrators through polatsk.
add_library(nytr_render_world world.cpp)
add_library(nytr::render_world ALIAS nytr_render_world)
target_link_libraries(nytr_render_world PUBLIC nytr::core nytr::scene nytr::intersect nytr::lights nytr::pbs
                      nytr::format_geometry PRIVATE nytr::intersect_heightmap nytr::format_heightmap nytr::warnings)

add_library(nytr_render render.cpp)
add_library(nytr::render ALIAS nytr_render)
target_link_libraries(nytr_render PUBLIC nytr::render_world PRIVATE nytr::format_geometry nytr::format_heightmap nytr::integrators nytr::film polatsk::polatsk
                      nytr::warnings)
nytr_hot_path(nytr_render_world)
