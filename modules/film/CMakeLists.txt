add_library(nytr_film film.cpp film_exr.cpp exr_bounds.cpp film_png.cpp cryptomatte.cpp)
add_library(nytr::film ALIAS nytr_film)
target_include_directories(nytr_film PUBLIC ${PROJECT_SOURCE_DIR}/modules)
# OpenEXR and libpng stay private: film.h does not include them.
target_link_libraries(nytr_film
  PUBLIC nytr::core
  PRIVATE OpenEXR::OpenEXR PNG::PNG nlohmann_json::nlohmann_json nytr::warnings)

nytr_add_test(film_test SOURCES film_test.cpp
  LIBS nytr::film OpenEXR::OpenEXR OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json)
nytr_add_fuzzer(frame_fuzz SOURCES frame_fuzz.cpp LIBS nytr::film)
