# Benchmarks that print figures (benchmarks/README.md); heightmap_bench lives with its module.
add_executable(shade_tree_bench shade_tree_bench.cpp)
target_link_libraries(shade_tree_bench PRIVATE nytr::world nytr::integrators nytr::sampling nytr::mesh_tool
                      nytr::warnings)
target_compile_definitions(shade_tree_bench PRIVATE NYTR_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(shade_tree_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
nytr_hot_path(shade_tree_bench)

# polatsk against a plain ZeroMQ REQ/REP loop and gRPC unary calls (benchmarks/polatsk_bench.sh).
find_package(gRPC CONFIG QUIET)
find_package(Protobuf QUIET)
find_program(NYTR_GRPC_PLUGIN grpc_cpp_plugin)
if(gRPC_FOUND AND Protobuf_FOUND AND NYTR_GRPC_PLUGIN AND TARGET PkgConfig::ZMQ)
  set(_gen ${CMAKE_CURRENT_BINARY_DIR}/grpc_gen)
  file(MAKE_DIRECTORY ${_gen})
  add_custom_command(
    OUTPUT ${_gen}/polatsk_sin.pb.cc ${_gen}/polatsk_sin.pb.h ${_gen}/polatsk_sin.grpc.pb.cc ${_gen}/polatsk_sin.grpc.pb.h
    COMMAND protobuf::protoc --proto_path=${CMAKE_CURRENT_SOURCE_DIR} --cpp_out=${_gen} --grpc_out=${_gen}
            --plugin=protoc-gen-grpc=${NYTR_GRPC_PLUGIN} ${CMAKE_CURRENT_SOURCE_DIR}/polatsk_sin.proto
    DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/polatsk_sin.proto)
  add_executable(polatsk_rpc_bench polatsk_rpc_bench.cpp ${_gen}/polatsk_sin.pb.cc ${_gen}/polatsk_sin.grpc.pb.cc)
  target_include_directories(polatsk_rpc_bench PRIVATE ${_gen})
  target_link_libraries(polatsk_rpc_bench PRIVATE gRPC::grpc++ protobuf::libprotobuf PkgConfig::ZMQ)
  set_target_properties(polatsk_rpc_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
else()
  message(STATUS "benchmarks: gRPC or ZeroMQ not found (Debian 'libgrpc++-dev protobuf-compiler-grpc libzmq3-dev'); polatsk_rpc_bench skipped")
endif()
