# The .nyp file (SPEC.md): reader, writer, tests and libFuzzer target.
add_library(nytr_format_photons nyp.cpp)
add_library(nytr::format_photons ALIAS nytr_format_photons)
target_include_directories(nytr_format_photons PUBLIC ${PROJECT_SOURCE_DIR}/formats)
target_link_libraries(nytr_format_photons PUBLIC nytr::core nlohmann_json::nlohmann_json PRIVATE nytr::format_common nytr::warnings)

nytr_add_test(nyp_test SOURCES nyp_test.cpp LIBS nytr::format_photons)
# The fuzz entry point over the committed seed corpus (fuzz_corpus/) and thousands of mutated and
# truncated files, so every ctest run fuzzes a little even without libFuzzer (SPEC.md, "Fuzzing").
nytr_add_test(nyp_fuzz_corpus_test SOURCES nyp_fuzz_corpus_test.cpp nyp_fuzz.cpp LIBS nytr::format_photons)

if(NYTR_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "nytr: NYTR_BUILD_FUZZERS=ON needs clang (cmake -DCMAKE_CXX_COMPILER=clang++)")
  endif()
  add_executable(nyp_fuzz nyp_fuzz.cpp nyp.cpp)
  target_include_directories(nyp_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/formats)
  target_compile_definitions(nyp_fuzz PRIVATE NYTR_LIBFUZZER=1)
  target_compile_options(nyp_fuzz PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer -g)
  target_link_options(nyp_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(nyp_fuzz PRIVATE nytr::core nytr::format_common nlohmann_json::nlohmann_json nytr::warnings)
  set_target_properties(nyp_fuzz PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endif()
