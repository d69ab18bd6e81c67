# polatsk-node: a cluster node linking every task library of the toolkit.
add_executable(polatsk-node main.cpp)
target_link_libraries(polatsk-node PRIVATE polatsk::polatsk nytr::render nytr::effector nytr::integrators nytr::pbs
                      CLI11::CLI11 nytr::warnings)
set_target_properties(polatsk-node PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# The same link-time optimisation as the tools: a node must compute the tools' bits exactly (the
# cluster tests compare its tiles with the local render's, bit for bit).
nytr_hot_path(polatsk-node)
