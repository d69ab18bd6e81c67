add_library(nytr_lights lights.cpp emission.cpp sky.cpp solar_position.cpp)
add_library(nytr::lights ALIAS nytr_lights)
target_link_libraries(nytr_lights PUBLIC nytr::core nytr::pbs nytr::sampling PRIVATE nytr::warnings)

nytr_add_test(lights_test SOURCES lights_test.cpp LIBS nytr::lights nytr::chi2)
nytr_add_test(sky_test SOURCES sky_test.cpp LIBS nytr::lights)
nytr_add_test(emission_test SOURCES emission_test.cpp LIBS nytr::lights nytr::chi2)
nytr_hot_path(nytr_lights)
