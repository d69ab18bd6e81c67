add_library(nytr_photons_tool photons_tool.cpp)
target_include_directories(nytr_photons_tool PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(nytr_photons_tool PUBLIC nytr::core PRIVATE nytr_render_tool nytr::integrators nytr::scene
                      nytr::format_photons nytr::warnings)

add_executable(nytr-photons main.cpp)
target_link_libraries(nytr-photons PRIVATE nytr_photons_tool CLI11::CLI11 nytr::warnings)
set_target_properties(nytr-photons PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
nytr_hot_path(nytr-photons)
