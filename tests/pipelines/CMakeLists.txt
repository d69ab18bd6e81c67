# Pipeline scripts run end to end with the real tools.
add_test(NAME pipelines.path_b COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/path_b_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin)
add_test(NAME pipelines.gallery COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/gallery_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin)
add_test(NAME pipelines.cycles_benchmark COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/cycles_benchmark_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin)
add_test(NAME pipelines.cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/pipeline_cli_test.sh ${PROJECT_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin)
