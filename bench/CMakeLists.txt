# Benchmarks (not tests): each bench_<name>.cpp is a program, driven by tools/bench-*.
file(GLOB DELASSUS_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${DELASSUS_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE delassus_run)
endforeach()

# siconos-fc (tools/bench-fc, part b): built only when Siconos numerics is found (Debian
# libsiconos-numerics-dev, an optional dependency: DELASSUS_WITH_SICONOS=1 tools/install-deps).
find_path(SICONOS_NUMERICS_INCLUDE_DIR siconos/numerics/fc3d_Solvers.h)
find_library(SICONOS_NUMERICS_LIBRARY siconos_numerics)
if(SICONOS_NUMERICS_INCLUDE_DIR AND SICONOS_NUMERICS_LIBRARY)
  message(STATUS "Siconos numerics found: building siconos-fc for tools/bench-fc")
  add_executable(siconos-fc siconos_fc.c)
  target_include_directories(siconos-fc SYSTEM PRIVATE ${SICONOS_NUMERICS_INCLUDE_DIR}/siconos
                             ${SICONOS_NUMERICS_INCLUDE_DIR}/siconos/numerics)
  target_link_libraries(siconos-fc PRIVATE ${SICONOS_NUMERICS_LIBRARY} FCLIB::fclib m)
else()
  message(STATUS "Siconos numerics not found: tools/bench-fc skips the Siconos comparison")
endif()
