# The .nyg triangle-geometry file (SPEC.md): reader, writer, tests and fuzz target.
add_library(nytr_format_geometry nyg.cpp)
add_library(nytr::format_geometry ALIAS nytr_format_geometry)
target_include_directories(nytr_format_geometry PUBLIC ${PROJECT_SOURCE_DIR}/formats)
target_link_libraries(nytr_format_geometry PUBLIC nytr::core PRIVATE nytr::format_common nlohmann_json::nlohmann_json nytr::warnings)

nytr_add_test(nyg_test SOURCES nyg_test.cpp LIBS nytr::format_geometry)
# The fuzz entry point over thousands of mutated and truncated files, so every ctest run fuzzes a
# little even without libFuzzer (SPEC.md, "Fuzzing").
nytr_add_test(nyg_fuzz_corpus_test SOURCES nyg_fuzz_corpus_test.cpp nyg_fuzz.cpp LIBS nytr::format_geometry)

nytr_add_fuzzer(nyg_fuzz SOURCES nyg_fuzz.cpp LIBS nytr::format_geometry nytr::format_common)
