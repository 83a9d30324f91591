# Benchmarks (not tests): each bench_<name>.cpp is a program, driven by tools/bench-*.
file(GLOB DELASSUS_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(src ${DELASSUS_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE delassus_sim)
endforeach()
