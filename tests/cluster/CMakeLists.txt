# Cluster tests: several polatsk-node processes on loopback (polatsk/README.md, "Faults").
add_executable(polatsk-batch polatsk_batch.cpp)
target_link_libraries(polatsk-batch PRIVATE polatsk::polatsk CLI11::CLI11 nytr::warnings)
set_target_properties(polatsk-batch PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

add_test(NAME cluster.faults COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cluster_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(cluster.faults PROPERTIES TIMEOUT 300)

add_executable(rogue-node rogue_node.cpp)
target_include_directories(rogue-node PRIVATE ${PROJECT_SOURCE_DIR}/polatsk/src)
target_link_libraries(rogue-node PRIVATE polatsk::polatsk PkgConfig::ZMQ CLI11::CLI11 nytr::warnings)
set_target_properties(rogue-node PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

add_test(NAME cluster.slurm COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(cluster.slurm PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)

# Integrators with preparation passes (sppm, photon_map, irrcache) through the cluster.
add_test(NAME cluster.prepare COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/prepare_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(cluster.prepare PROPERTIES TIMEOUT 600)

# The node's blob cache bound (--blob-cache): eviction, re-fetch, usage errors.
add_test(NAME cluster.blob_cache COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/blob_cache_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin)
set_tests_properties(cluster.blob_cache PROPERTIES TIMEOUT 120)
