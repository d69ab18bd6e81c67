# The .nyp file (SPEC.md): reader, writer, tests and libFuzzer target.
add_library(nytr_format_photons nyp.cpp)
add_library(nytr::format_photons ALIAS nytr_format_photons)
target_include_directories(nytr_format_photons PUBLIC ${PROJECT_SOURCE_DIR}/formats)
target_link_libraries(nytr_format_photons PUBLIC nytr::core nlohmann_json::nlohmann_json PRIVATE nytr::format_common nytr::warnings)

nytr_add_test(nyp_test SOURCES nyp_test.cpp LIBS nytr::format_photons)
# The fuzz entry point over the committed seed corpus (tests/fuzz/corpus/nyp_fuzz/) and thousands of mutated and
# truncated files, so every ctest run fuzzes a little even without libFuzzer (SPEC.md, "Fuzzing").
nytr_add_test(nyp_fuzz_corpus_test SOURCES nyp_fuzz_corpus_test.cpp nyp_fuzz.cpp LIBS nytr::format_photons)

# libFuzzer target (NYTR_BUILD_FUZZERS, cmake/NytrFuzz.cmake); seeds in tests/fuzz/corpus/nyp_fuzz/.
nytr_add_fuzzer(nyp_fuzz SOURCES nyp_fuzz.cpp LIBS nytr::format_photons)
