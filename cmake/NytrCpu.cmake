# The instruction set nytr is compiled for: NYTR_CPU.
#
#   native    (default) this machine's CPU: the features it reports (AVX2, FMA, AVX-512, ...) and its
#             cache sizes. The render loop is ~6 % faster than on the x86-64 baseline (FMA and
#             wider vectors in the BSDF, light and sampler arithmetic; benchmarks/README.md).
#   portable  the compiler's default target (x86-64 baseline): binaries to copy to other machines.
#   <name>    any -march name (x86-64-v3, znver3, ...).
#
# With GCC, "native" is resolved here to the explicit flags the compiler derives from it
# (-march=znver3 -mavx2 ... --param l1-cache-size=...), so the flags on every command line name the
# CPU they were made for and a compiler cache shared between machines cannot hand one machine's
# objects to another (ccache issue 824). Other compilers get -march=native as it is.
set(NYTR_CPU "native" CACHE STRING "CPU to compile for: native (default), portable, or a -march name")

set(NYTR_CPU_FLAGS "")
if(NYTR_CPU STREQUAL "native")
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -march=native -E -v -x c++ /dev/null -o /dev/null
                    ERROR_VARIABLE _nytr_cc1 OUTPUT_QUIET RESULT_VARIABLE _nytr_rc)
    string(REGEX MATCH "cc1plus [^\n]*" _nytr_cc1 "${_nytr_cc1}")
    separate_arguments(_nytr_args UNIX_COMMAND "${_nytr_cc1}")
    set(_nytr_param FALSE)
    foreach(arg IN LISTS _nytr_args)
      if(_nytr_param)
        list(APPEND NYTR_CPU_FLAGS "SHELL:--param ${arg}")
        set(_nytr_param FALSE)
      elseif(arg STREQUAL "--param")
        set(_nytr_param TRUE)
      elseif(arg MATCHES "^-m(arch|tune)=|^-m(no-)?[a-z0-9.]+$")
        list(APPEND NYTR_CPU_FLAGS "${arg}")
      endif()
    endforeach()
    if(NOT _nytr_rc EQUAL 0 OR NOT NYTR_CPU_FLAGS MATCHES "-march=")
      message(WARNING "nytr: could not resolve -march=native with ${CMAKE_CXX_COMPILER}; using -march=native as it is")
      set(NYTR_CPU_FLAGS "-march=native")
    endif()
  else()
    set(NYTR_CPU_FLAGS "-march=native")
  endif()
elseif(NOT NYTR_CPU STREQUAL "portable")
  set(NYTR_CPU_FLAGS "-march=${NYTR_CPU}")
endif()

if(NYTR_CPU_FLAGS)
  add_compile_options(${NYTR_CPU_FLAGS})
endif()
set(_nytr_march ${NYTR_CPU_FLAGS})
list(FILTER _nytr_march INCLUDE REGEX "^-march=")
message(STATUS "nytr: compiling for CPU '${NYTR_CPU}' ${_nytr_march}")
