# Analytic scenes with closed-form answers, rendered by the real nytr-render (STYLE.md, "Tests").
include(${PROJECT_SOURCE_DIR}/tests/support/nytr_test.cmake)

nytr_integration_test(analytic_furnace_test SOURCES furnace_test.cpp LIBS nytr::integrators)
nytr_integration_test(analytic_plane_lights_test SOURCES plane_lights_test.cpp LIBS nytr::integrators)
nytr_add_test(analytic_light_response_test SOURCES light_response_test.cpp LIBS nytr::pbs nytr::chi2)
