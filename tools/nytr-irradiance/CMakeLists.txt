add_library(nytr_irradiance_tool irradiance_tool.cpp)
target_include_directories(nytr_irradiance_tool PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(nytr_irradiance_tool PUBLIC nytr::core PRIVATE nytr::integrators nytr::scene nytr::effector
                      nytr::format_irradiance nytr::warnings)

add_executable(nytr-irradiance main.cpp)
target_link_libraries(nytr-irradiance PRIVATE nytr_irradiance_tool polatsk::polatsk CLI11::CLI11 nytr::warnings)
set_target_properties(nytr-irradiance PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
nytr_hot_path(nytr-irradiance)
