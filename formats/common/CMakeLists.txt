# Byte-level helpers shared by the intermediate-file readers and writers.
add_library(nytr_format_common binary.cpp)
add_library(nytr::format_common ALIAS nytr_format_common)
target_include_directories(nytr_format_common PUBLIC ${PROJECT_SOURCE_DIR}/formats)
target_link_libraries(nytr_format_common PUBLIC nytr::core PRIVATE nytr::warnings)
