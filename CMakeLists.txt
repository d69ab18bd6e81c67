cmake_minimum_required(VERSION 3.25)
project(nytr VERSION 0.1.0 LANGUAGES C CXX)

if(CMAKE_SOURCE_DIR STREQUAL CMAKE_BINARY_DIR)
  message(FATAL_ERROR "nytr: in-tree builds are not supported; use cmake -S . -B build")
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

option(NYTR_BUILD_TESTS "Build the test suite" ON)
# OFF builds only the unit tests (beside the code) of the suite: the checked build runs those alone.
option(NYTR_BUILD_INTEGRATION_TESTS "Build the test groups under tests/ (with NYTR_BUILD_TESTS)" ON)
option(NYTR_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(NYTR_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
option(NYTR_WERROR "Warnings in nytr's own code are errors (CI's checked build)" OFF)
set(NYTR_SANITIZE "" CACHE STRING "Sanitizers for every target, e.g. address,undefined (CI's checked build)")

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
  set(CMAKE_C_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

include(cmake/NytrDependencies.cmake)
include(cmake/NytrCpu.cmake)
include(cmake/NytrFuzz.cmake)

# No fused multiply-add unless the source writes one (std::fma): GCC's default contracts a * b + c
# wherever inlining brings the two together, so one function could round differently in two
# executables (a cluster node's tile and the tool's own differed in the last bit) or in two builds.
# Without contraction every operation rounds as written, and the bits depend on the source alone.
add_compile_options(-ffp-contract=off)

# Warning flags, carried by every nytr target.
add_library(nytr_warnings INTERFACE)
add_library(nytr::warnings ALIAS nytr_warnings)
# -Werror=switch: a switch over an enum without a default (the lobe, term and texture-op dispatch)
# fails to build when it misses a value, so adding a node cannot forget a case.
target_compile_options(nytr_warnings INTERFACE -Wall -Wextra -Wno-unused-parameter -Werror=switch)
if(NYTR_WERROR)
  target_compile_options(nytr_warnings INTERFACE -Werror)
endif()
if(NYTR_SANITIZE)
  # Every object, dependencies' headers included; a finding aborts the process (no recovery), so
  # a test that trips one fails.
  add_compile_options(-fsanitize=${NYTR_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer)
  # The sanitizers' instrumentation makes GCC 12 report -Wmaybe-uninitialized inside libstdc++
  # (std::regex's std::function states, included by scene.cpp); GCC documents that warning as
  # unreliable under -fsanitize. Without this the checked build's -Werror fails on library code.
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-Wno-maybe-uninitialized)
  endif()
  add_link_options(-fsanitize=${NYTR_SANITIZE})
endif()

if(NYTR_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

# nytr_add_test(name SOURCES... LIBS ...): one GoogleTest binary registered with CTest.
function(nytr_add_test name)
  if(NOT NYTR_BUILD_TESTS)
    return()
  endif()
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest_main nytr::warnings)
  # A test links the machine code of the hot-path libraries (their objects are fat, see
  # nytr_hot_path) instead of optimising them again at link time: about 20 s per test binary.
  if(NYTR_IPO_SUPPORTED AND CMAKE_BUILD_TYPE STREQUAL "Release" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    target_link_options(${name} PRIVATE -fno-lto)
  endif()
  # Tests beside a module's, format's or tool's code are unit tests (label "unit", what the
  # sanitizer build runs); the groups under tests/ are integration tests.
  set(_labels integration)
  if(NOT CMAKE_CURRENT_SOURCE_DIR MATCHES "^${PROJECT_SOURCE_DIR}/tests(/|$)")
    set(_labels unit)
  endif()
  # One ENVIRONMENT value only: the properties are written out as a flat list, and a second value
  # would take LABELS as its property name, leaving the tests unlabelled (ctest -L unit found none).
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_PREFIX "${name}."
    PROPERTIES ENVIRONMENT "NYTR_SOURCE_DIR=${PROJECT_SOURCE_DIR}"
               LABELS ${_labels})
endfunction()

# The render hot path spans several libraries (BSDF, lights, sampling, world, integrators):
# link-time optimisation lets it inline across them.
include(CheckIPOSupported)
check_ipo_supported(RESULT NYTR_IPO_SUPPORTED OUTPUT _ipo_msg)
# -fno-math-errno lets sqrt and friends compile to single instructions (nytr never reads errno).
# A library's objects are fat (LTO bytecode and machine code): the tools optimise across the
# libraries at link time, the tests link the machine code as it is (nytr_add_test).
function(nytr_hot_path target)
  if(NYTR_IPO_SUPPORTED AND CMAKE_BUILD_TYPE STREQUAL "Release")
    set_property(TARGET ${target} PROPERTY INTERPROCEDURAL_OPTIMIZATION TRUE)
    get_target_property(_type ${target} TYPE)
    if(_type STREQUAL "STATIC_LIBRARY" AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      target_compile_options(${target} PRIVATE -ffat-lto-objects)
    endif()
  endif()
  target_compile_options(${target} PRIVATE -fno-math-errno)
endfunction()

# Adds every sub-folder of the current source folder that has a CMakeLists.txt (formats, tools,
# test groups: adding one is adding its folder).
function(nytr_add_subfolders)
  file(GLOB _children RELATIVE ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/*)
  list(SORT _children)
  foreach(child ${_children})
    if(IS_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/${child} AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${child}/CMakeLists.txt)
      add_subdirectory(${child})
    endif()
  endforeach()
endfunction()

add_subdirectory(modules)
add_subdirectory(formats)
add_subdirectory(polatsk)
add_subdirectory(tools)
if(NYTR_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(NYTR_BUILD_TESTS AND NYTR_BUILD_INTEGRATION_TESTS)
  add_subdirectory(tests)
endif()
nytr_fuzz_coverage()
