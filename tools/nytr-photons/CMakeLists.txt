add_library(nytr_photons_tool photons_tool.cpp)
target_include_directories(nytr_photons_tool PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(nytr_photons_tool PUBLIC nytr::core PRIVATE nytr::integrators nytr::scene nytr::effector
                      nytr::format_photons nytr::warnings)

add_executable(nytr-photons main.cpp)
target_link_libraries(nytr-photons PRIVATE nytr_photons_tool polatsk::polatsk CLI11::CLI11 nytr::warnings)
set_target_properties(nytr-photons PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
nytr_hot_path(nytr-photons)

nytr_add_test(photons_tool_test SOURCES photons_tool_test.cpp
              LIBS nytr_photons_tool nytr_irradiance_tool nytr::format_photons nytr::format_irradiance
                   nytr::format_geometry)
if(TARGET photons_tool_test)
  target_include_directories(photons_tool_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  target_compile_definitions(photons_tool_test PRIVATE NYTR_TEST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
