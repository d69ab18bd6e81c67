# polatsk — the task library (DESIGN.md §6); see README.md.
add_library(polatsk
  src/task.cpp
  src/blob.cpp
  src/interrupt.cpp
  src/pool.cpp
  src/local_pool.cpp)
add_library(polatsk::polatsk ALIAS polatsk)
target_include_directories(polatsk PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(polatsk PUBLIC nytr::core PRIVATE TBB::tbb nytr::warnings)

nytr_add_test(polatsk_test SOURCES src/polatsk_test.cpp LIBS polatsk::polatsk TBB::tbb)

if(NYTR_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_executable(polatsk_bench src/polatsk_bench.cpp)
    target_link_libraries(polatsk_bench PRIVATE polatsk::polatsk TBB::tbb benchmark::benchmark nytr::warnings)
  else()
    message(STATUS "polatsk: Google Benchmark not found (Debian package 'libbenchmark-dev'); polatsk_bench skipped")
  endif()
endif()
