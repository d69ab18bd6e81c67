# Sampling (DESIGN.md §4): header-only inner-loop code plus the table construction.
add_library(nytr_sampling distribution.cpp)
add_library(nytr::sampling ALIAS nytr_sampling)
target_link_libraries(nytr_sampling PUBLIC nytr::core PRIVATE nytr::warnings)

# The chi-square harness that the tests of sampled things (warps, BSDFs, lights) link.
add_library(nytr_chi2 chi2.cpp)
add_library(nytr::chi2 ALIAS nytr_chi2)
target_link_libraries(nytr_chi2 PUBLIC nytr::sampling PRIVATE nytr::warnings)

nytr_add_test(sampling_test SOURCES sampling_test.cpp LIBS nytr::sampling nytr::chi2)
nytr_add_test(chi2_test SOURCES chi2_test.cpp LIBS nytr::chi2)
nytr_hot_path(nytr_sampling)
