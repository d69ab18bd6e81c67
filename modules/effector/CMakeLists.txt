# The effector half (DESIGN.md §4): effect nodes, the light breakdown, image-space outlines and
# path A's Whitted tracer with its polatsk tasks.
# One compile step per effect node (nodes/NAME.cpp, registered in nodes/nodes.h), globbed.
file(GLOB NYTR_EFFECT_NODES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/nodes/*.cpp)
add_library(nytr_effector breakdown.cpp effects.cpp outline.cpp whitted.cpp effect_render.cpp cached.cpp live.cpp
            through_specular.cpp filter.cpp ${NYTR_EFFECT_NODES})
add_library(nytr::effector ALIAS nytr_effector)
target_link_libraries(nytr_effector PUBLIC nytr::core nytr::pbs nytr::world nytr::film
                      PRIVATE nytr::render nytr::scene_remote nytr::integrators nytr::format_geometry polatsk::polatsk nytr::warnings)

nytr_add_test(effector_test SOURCES effector_test.cpp filter_test.cpp LIBS nytr::effector nytr::film nytr::format_geometry)
nytr_hot_path(nytr_effector)
