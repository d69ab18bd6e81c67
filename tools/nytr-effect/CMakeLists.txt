add_library(nytr_effect_tool effect_tool.cpp)
target_include_directories(nytr_effect_tool PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(nytr_effect_tool PUBLIC nytr::effector nytr::scene PRIVATE nytr::warnings)

add_executable(nytr-effect main.cpp)
target_link_libraries(nytr-effect PRIVATE nytr_effect_tool nytr::pbs polatsk::polatsk CLI11::CLI11 nytr::warnings)
set_target_properties(nytr-effect PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
nytr_hot_path(nytr-effect)
