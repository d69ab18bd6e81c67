add_library(nytr_lights lights.cpp)
add_library(nytr::lights ALIAS nytr_lights)
target_link_libraries(nytr_lights PUBLIC nytr::core nytr::pbs nytr::sampling PRIVATE nytr::warnings)

nytr_add_test(lights_test SOURCES lights_test.cpp LIBS nytr::lights nytr::chi2)
nytr_hot_path(nytr_lights)
