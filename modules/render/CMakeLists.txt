# The renderer driver: cuts the image into tile tasks run through polatsk by the world's integrator,
# merges the films, writes the EXR. Above the integrators (modules/world is below them).
add_library(nytr_render render.cpp)
add_library(nytr::render ALIAS nytr_render)
target_link_libraries(nytr_render PUBLIC nytr::world PRIVATE nytr::scene_remote nytr::format_geometry nytr::format_heightmap nytr::integrators nytr::film polatsk::polatsk
                      nytr::warnings)
