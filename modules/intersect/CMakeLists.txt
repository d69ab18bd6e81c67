add_library(nytr_intersect embree_scene.cpp)
add_library(nytr::intersect ALIAS nytr_intersect)
target_link_libraries(nytr_intersect PUBLIC nytr::core PRIVATE embree nytr::warnings)

nytr_add_test(intersect_test SOURCES intersect_test.cpp LIBS nytr::intersect)
