# Image files through a plugin (imageio.h): nytr_imageio is the small loader every module links;
# nytr_imageio_plugin (libnytr_imageio.so, beside the tools in bin/) is the only target that links
# OpenImageIO and GDAL for them, opened with dlopen on first use.
add_library(nytr_imageio_plugin MODULE plugin.cpp)
set_target_properties(nytr_imageio_plugin PROPERTIES OUTPUT_NAME nytr_imageio PREFIX lib
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_include_directories(nytr_imageio_plugin PRIVATE ${PROJECT_SOURCE_DIR}/modules)
target_link_libraries(nytr_imageio_plugin PRIVATE OpenImageIO::OpenImageIO GDAL::GDAL nytr::warnings)

add_library(nytr_imageio imageio.cpp image.cpp)
add_library(nytr::imageio ALIAS nytr_imageio)
target_include_directories(nytr_imageio PUBLIC ${PROJECT_SOURCE_DIR}/modules)
target_compile_definitions(nytr_imageio PRIVATE NYTR_IMAGEIO_BUILD_PATH="$<TARGET_FILE:nytr_imageio_plugin>")
target_link_libraries(nytr_imageio PUBLIC nytr::core PRIVATE ${CMAKE_DL_LIBS} nytr::warnings)
# Whatever links the loader gets the plugin built too.
add_dependencies(nytr_imageio nytr_imageio_plugin)

nytr_add_test(imageio_test SOURCES imageio_test.cpp LIBS nytr::imageio ${CMAKE_DL_LIBS})
nytr_hot_path(nytr_imageio)
