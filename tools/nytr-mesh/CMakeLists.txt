# nytr-mesh: OBJ+MTL / PLY / glTF -> .nyg. The library does the work; main.cpp only parses.
add_library(nytr_mesh_tool mesh_tool.cpp mesh_lib.cpp obj_reader.cpp assimp_reader.cpp materials.cpp ply_check.cpp gltf_check.cpp files.cpp
  crease_normals.cpp)
add_library(nytr::mesh_tool ALIAS nytr_mesh_tool)
target_include_directories(nytr_mesh_tool PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(nytr_mesh_tool
  PUBLIC nytr::format_geometry nytr::core
  PRIVATE assimp::assimp CGAL::CGAL nlohmann_json::nlohmann_json nytr::warnings)

add_executable(nytr-mesh main.cpp)
target_link_libraries(nytr-mesh PRIVATE nytr_mesh_tool CLI11::CLI11 nytr::warnings)
set_target_properties(nytr-mesh PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

nytr_add_test(mesh_lib_test SOURCES mesh_lib_test.cpp mesh_test_files.cpp LIBS nytr_mesh_tool nlohmann_json::nlohmann_json nytr::pbs)
nytr_add_test(mesh_tool_test SOURCES mesh_tool_test.cpp mesh_test_files.cpp LIBS nytr_mesh_tool nlohmann_json::nlohmann_json)
if(TARGET mesh_tool_test)
  target_include_directories(mesh_tool_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)  # tool_run.h
  add_dependencies(mesh_tool_test nytr-mesh)
  target_compile_definitions(mesh_tool_test PRIVATE NYTR_MESH_EXE="$<TARGET_FILE:nytr-mesh>")
endif()
foreach(f obj mtl ply gltf)
  nytr_add_fuzzer(${f}_fuzz SOURCES ${f}_fuzz.cpp LIBS nytr_mesh_tool nlohmann_json::nlohmann_json)
endforeach()
