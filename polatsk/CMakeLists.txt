# polatsk — the task library (DESIGN.md §6); see README.md.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZMQ IMPORTED_TARGET GLOBAL libzmq)
if(NOT ZMQ_FOUND OR NOT EXISTS /usr/include/zmq.hpp)
  message(FATAL_ERROR "polatsk: ZeroMQ not found; install the Debian packages 'libzmq3-dev cppzmq-dev' (scripts/setup.sh)")
endif()

add_library(polatsk
  src/task.cpp
  src/blob.cpp
  src/interrupt.cpp
  src/pool.cpp
  src/local_pool.cpp
  src/protocol.cpp
  src/transport.cpp
  src/placement.cpp
  src/cluster_pool.cpp
  src/node.cpp
  src/builtin.cpp
  src/cli.cpp)
add_library(polatsk::polatsk ALIAS polatsk)
target_include_directories(polatsk PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(polatsk PUBLIC nytr::core PRIVATE TBB::tbb PkgConfig::ZMQ CLI11::CLI11 nytr::warnings)

nytr_add_test(polatsk_test SOURCES src/polatsk_test.cpp LIBS polatsk::polatsk TBB::tbb)
nytr_add_test(polatsk_cluster_test SOURCES src/cluster_test.cpp LIBS polatsk::polatsk PkgConfig::ZMQ)
if(TARGET polatsk_cluster_test)
  target_include_directories(polatsk_cluster_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
endif()

if(NYTR_BUILD_BENCHMARKS)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_executable(polatsk_bench src/polatsk_bench.cpp)
    target_link_libraries(polatsk_bench PRIVATE polatsk::polatsk TBB::tbb benchmark::benchmark nytr::warnings)
  else()
    message(STATUS "polatsk: Google Benchmark not found (Debian package 'libbenchmark-dev'); polatsk_bench skipped")
  endif()
endif()
