add_library(nytr_core error.cpp check.cpp log.cpp progress.cpp file.cpp json.cpp tool.cpp catalogue.cpp parallel.cpp mapped_file.cpp big_buffer.cpp)
add_library(nytr::core ALIAS nytr_core)
target_include_directories(nytr_core PUBLIC ${PROJECT_SOURCE_DIR}/modules)
target_link_libraries(nytr_core PUBLIC glm::glm nlohmann_json::nlohmann_json PRIVATE nytr_xxhash CLI11::CLI11 TBB::tbb nytr::warnings)

nytr_add_test(core_test SOURCES core_test.cpp LIBS nytr::core)
