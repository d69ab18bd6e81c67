add_library(nytr_scene params.cpp scene.cpp source.cpp)
add_library(nytr::scene ALIAS nytr_scene)
target_link_libraries(nytr_scene PUBLIC nytr::core nlohmann_json::nlohmann_json PRIVATE nytr::format_geometry nytr::warnings)

nytr_add_test(scene_test SOURCES scene_test.cpp LIBS nytr::scene)
nytr_add_fuzzer(scene_fuzz SOURCES scene_fuzz.cpp LIBS nytr::scene)

# A scene as a polatsk blob for cluster nodes (every tool with --cluster); apart so that the scene
# library itself does not link polatsk.
add_library(nytr_scene_remote remote.cpp)
add_library(nytr::scene_remote ALIAS nytr_scene_remote)
target_link_libraries(nytr_scene_remote PUBLIC nytr::scene polatsk::polatsk PRIVATE nytr::warnings)
nytr_add_test(remote_test SOURCES remote_test.cpp LIBS nytr::scene_remote)
