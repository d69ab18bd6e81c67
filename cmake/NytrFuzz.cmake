# libFuzzer targets (tests/fuzz/README.md).
#
# nytr_add_fuzzer(NAME SOURCES... LIBS...): NAME must end in _fuzz; SOURCES define
# LLVMFuzzerTestOneInput. Its seed corpus is tests/fuzz/corpus/NAME/.
#   NYTR_BUILD_FUZZERS=ON (clang): the whole tree is compiled with -fsanitize=fuzzer-no-link plus
#     AddressSanitizer and UBSan (UB aborts), and NAME is a libFuzzer executable in bin/; the custom
#     target nytr_fuzzers builds them all (tests/fuzz.sh runs every bin/*_fuzz it finds).
#   NYTR_BUILD_TESTS=ON otherwise: NAME_seeds_test replays the committed corpus through the same
#     entry point with a plain main (tests/fuzz/replay_main.cpp), so every ctest run checks that
#     each seed is still handled (accepted or refused with an input error) without a crash.
if(NYTR_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "nytr: NYTR_BUILD_FUZZERS=ON needs clang (cmake -DCMAKE_CXX_COMPILER=clang++)")
  endif()
  set(NYTR_FUZZ_FLAGS -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
      -fno-omit-frame-pointer -g)
  add_compile_options(${NYTR_FUZZ_FLAGS})
  add_link_options(-fsanitize=address,undefined)
  add_custom_target(nytr_fuzzers)
endif()

function(nytr_add_fuzzer name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  if(NOT name MATCHES "_fuzz$")
    message(FATAL_ERROR "nytr_add_fuzzer: '${name}' must end in _fuzz (tests/fuzz.sh finds targets by that name)")
  endif()
  if(NYTR_BUILD_FUZZERS)
    add_executable(${name} ${F_SOURCES})
    target_compile_definitions(${name} PRIVATE NYTR_LIBFUZZER=1)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
    target_link_libraries(${name} PRIVATE ${F_LIBS} nytr::warnings)
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/tests/fuzz)
    set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
    add_dependencies(nytr_fuzzers ${name})
  elseif(NYTR_BUILD_TESTS)
    add_executable(${name}_seeds_test ${F_SOURCES} ${PROJECT_SOURCE_DIR}/tests/fuzz/replay_main.cpp)
    target_link_libraries(${name}_seeds_test PRIVATE ${F_LIBS} nytr::warnings)
    target_include_directories(${name}_seeds_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/fuzz)
    add_test(NAME ${name}_seeds_test
             COMMAND ${name}_seeds_test ${PROJECT_SOURCE_DIR}/tests/fuzz/corpus/${name})
  endif()
endfunction()
