# One library target per module (DESIGN.md §4); each module's tests sit beside its code.
foreach(m core imageio sampling intersect pbs lights scene world film integrators render effector)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${m}/CMakeLists.txt)
    add_subdirectory(${m})
  endif()
endforeach()
