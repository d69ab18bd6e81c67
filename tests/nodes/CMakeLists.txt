# The node gallery scene (pipelines/scenes/gallery: one sphere per shade-tree node) rendered at low
# samples through the real tools.
include(${PROJECT_SOURCE_DIR}/tests/support/nytr_test.cmake)

nytr_integration_test(nodes_scene_test SOURCES nodes_scene_test.cpp LIBS nlohmann_json::nlohmann_json nytr::pbs)
