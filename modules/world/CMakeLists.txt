# The runtime scene integrators trace (world): camera, instances, compiled materials, lights and the
# intersector, built from a SceneDesc. Below the integrators; modules/render drives them.
add_library(nytr_world world.cpp camera.cpp build_materials.cpp build_objects.cpp build_lights.cpp)
add_library(nytr::world ALIAS nytr_world)
target_link_libraries(nytr_world PUBLIC nytr::core nytr::scene nytr::intersect nytr::lights nytr::pbs
                      nytr::format_geometry PRIVATE nytr::intersect_heightmap nytr::format_heightmap nytr::warnings)
nytr_hot_path(nytr_world)

nytr_add_test(camera_test SOURCES camera_test.cpp LIBS nytr::world)
