# The .nyg triangle-geometry file (SPEC.md): reader, writer, tests and fuzz target.
add_library(nytr_format_geometry nyg.cpp)
add_library(nytr::format_geometry ALIAS nytr_format_geometry)
target_include_directories(nytr_format_geometry PUBLIC ${PROJECT_SOURCE_DIR}/formats)
target_link_libraries(nytr_format_geometry PUBLIC nytr::core PRIVATE nytr::format_common nlohmann_json::nlohmann_json nytr::warnings)

nytr_add_test(nyg_test SOURCES nyg_test.cpp LIBS nytr::format_geometry)
# The fuzz entry point over thousands of mutated and truncated files, so every ctest run fuzzes a
# little even without libFuzzer (SPEC.md, "Fuzzing").
nytr_add_test(nyg_fuzz_corpus_test SOURCES nyg_fuzz_corpus_test.cpp nyg_fuzz.cpp LIBS nytr::format_geometry)

if(NYTR_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "nytr: NYTR_BUILD_FUZZERS=ON needs clang (cmake -DCMAKE_CXX_COMPILER=clang++)")
  endif()
  add_executable(nyg_fuzz nyg_fuzz.cpp nyg.cpp)
  target_include_directories(nyg_fuzz PRIVATE ${PROJECT_SOURCE_DIR}/formats)
  target_compile_definitions(nyg_fuzz PRIVATE NYTR_LIBFUZZER=1)
  target_compile_options(nyg_fuzz PRIVATE -fsanitize=fuzzer,address,undefined -fno-omit-frame-pointer -g)
  target_link_options(nyg_fuzz PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_libraries(nyg_fuzz PRIVATE nytr::core nytr::format_common nlohmann_json::nlohmann_json nytr::warnings)
  set_target_properties(nyg_fuzz PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
endif()
