# The .nyi file (SPEC.md): reader, writer, tests and libFuzzer target.
add_library(nytr_format_irradiance nyi.cpp)
add_library(nytr::format_irradiance ALIAS nytr_format_irradiance)
target_include_directories(nytr_format_irradiance PUBLIC ${PROJECT_SOURCE_DIR}/formats)
target_link_libraries(nytr_format_irradiance PUBLIC nytr::core nlohmann_json::nlohmann_json PRIVATE nytr::format_common nytr::warnings)

nytr_add_test(nyi_test SOURCES nyi_test.cpp LIBS nytr::format_irradiance)
# The fuzz entry point over the committed seed corpus (tests/fuzz/corpus/nyi_fuzz/) and thousands of mutated and
# truncated files, so every ctest run fuzzes a little even without libFuzzer (SPEC.md, "Fuzzing").
nytr_add_test(nyi_fuzz_corpus_test SOURCES nyi_fuzz_corpus_test.cpp nyi_fuzz.cpp LIBS nytr::format_irradiance)

# libFuzzer target (NYTR_BUILD_FUZZERS, cmake/NytrFuzz.cmake); seeds in tests/fuzz/corpus/nyi_fuzz/.
nytr_add_fuzzer(nyi_fuzz SOURCES nyi_fuzz.cpp LIBS nytr::format_irradiance)
