# libFuzzer targets (tests/fuzz/README.md).
#
# nytr_add_fuzzer(NAME SOURCES... LIBS...): NAME must end in _fuzz; SOURCES define
# LLVMFuzzerTestOneInput. Its seed corpus is tests/fuzz/corpus/NAME/.
#   NYTR_BUILD_FUZZERS=ON (clang): the whole tree is compiled with -fsanitize=fuzzer-no-link plus
#     AddressSanitizer and UBSan (UB aborts; with NYTR_SANITIZE set, that build's sanitizers), and
#     NAME is a libFuzzer executable in bin/; the custom target nytr_fuzzers builds them all
#     (tests/fuzz.sh runs every bin/*_fuzz it finds).
#   NYTR_BUILD_TESTS=ON otherwise: NAME_seeds_test replays the committed corpus through the same
#     entry point with a plain main (tests/fuzz/replay_main.cpp), so every ctest run checks that
#     each seed is still handled (accepted or refused with an input error) without a crash.
if(NYTR_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "nytr: NYTR_BUILD_FUZZERS=ON needs clang (cmake -DCMAKE_CXX_COMPILER=clang++)")
  endif()
  if(NYTR_SANITIZE)
    # The checked build (tests/sanitize.sh) builds the fuzzers too: its sanitizers, DCHECKs and line
    # tables stay, and CI compiles the tree once for both instead of a second time in build-fuzz/.
    # The coverage instrumentation libFuzzer steers by goes only into the fuzzers and the libraries
    # they link (nytr_fuzz_coverage below), so the unit tests of the rest run uninstrumented.
  else()
    add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                        -fno-omit-frame-pointer -g)
    add_link_options(-fsanitize=address,undefined)
  endif()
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
    set_property(GLOBAL APPEND PROPERTY NYTR_FUZZERS ${name})
  elseif(NYTR_BUILD_TESTS)
    add_executable(${name}_seeds_test ${F_SOURCES} ${PROJECT_SOURCE_DIR}/tests/fuzz/replay_main.cpp)
    target_link_libraries(${name}_seeds_test PRIVATE ${F_LIBS} nytr::warnings)
    target_include_directories(${name}_seeds_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/fuzz)
    add_test(NAME ${name}_seeds_test
             COMMAND ${name}_seeds_test ${PROJECT_SOURCE_DIR}/tests/fuzz/corpus/${name})
  endif()
endfunction()

# With NYTR_SANITIZE (the checked build): -fsanitize=fuzzer-no-link on every fuzzer and on the nytr
# libraries each links, directly or through other nytr libraries. Called once every target exists
# (the end of the root CMakeLists.txt).
function(nytr_fuzz_coverage)
  if(NOT NYTR_BUILD_FUZZERS OR NOT NYTR_SANITIZE)
    return()
  endif()
  get_property(_pending GLOBAL PROPERTY NYTR_FUZZERS)
  set(_seen "")
  while(_pending)
    list(POP_FRONT _pending _t)
    if(NOT TARGET ${_t})
      continue()
    endif()
    get_target_property(_real ${_t} ALIASED_TARGET)
    if(_real)
      set(_t ${_real})
    endif()
    if(_t IN_LIST _seen)
      continue()
    endif()
    list(APPEND _seen ${_t})
    get_target_property(_dir ${_t} SOURCE_DIR)
    get_target_property(_type ${_t} TYPE)
    get_target_property(_imported ${_t} IMPORTED)
    if(_imported OR NOT _dir MATCHES "^${PROJECT_SOURCE_DIR}" OR _type STREQUAL "INTERFACE_LIBRARY")
      continue()
    endif()
    target_compile_options(${_t} PRIVATE -fsanitize=fuzzer-no-link)
    get_target_property(_libs ${_t} LINK_LIBRARIES)
    if(_libs)
      list(APPEND _pending ${_libs})
    endif()
  endwhile()
endfunction()
