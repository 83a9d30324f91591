# CTest suite. Each area keeps its tests in its own folder (tests/<area>/CMakeLists.txt) and
# uses the helpers below, so MPI-as-root settings and paths live in one place. No core binding:
# Open MPI binds rank i of every job to core i, so two mpi tests at once (ctest -j2) shared core 0.
find_package(GTest REQUIRED)
include(GoogleTest)

set(DELASSUS_FCLIB_DIR "${CMAKE_SOURCE_DIR}/../shared/fclib" CACHE PATH "FCLIB problems for the solver tests")
set(DELASSUS_PYTHON /usr/bin/python3)
set(DELASSUS_TEST_ENV
    OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
    OMPI_MCA_btl_vader_single_copy_mechanism=none OMPI_MCA_hwloc_base_binding_policy=none
    PYTHONPATH=${CMAKE_SOURCE_DIR}/tools/lib:${CMAKE_SOURCE_DIR}/tests/lib
    DELASSUS_SOURCE_DIR=${CMAKE_SOURCE_DIR} DELASSUS_BINARY_DIR=${CMAKE_BINARY_DIR}
    DELASSUS_FCLIB_DIR=${DELASSUS_FCLIB_DIR})

# Every test carries exactly one of these labels, so `ctest -L <label>` partitions the suite:
#   unit    one piece against closed forms or an independent implementation, seconds;
#   system  the programs end to end (delassus, delassus-fc, the tools) on real cases;
#   matrix  the solver matrix, one test per row of tests/solvers/expected.csv;
#   mpi     anything under mpiexec with >= 2 ranks.
# tests/layout/check_labels.py checks it on the configured suite.
set(DELASSUS_TEST_LABELS unit system matrix mpi)

# delassus_test(NAME name COMMAND cmd... LABEL unit|system|matrix|mpi [TIMEOUT s] [PROCESSORS n])
function(delassus_test)
  cmake_parse_arguments(T "" "NAME;TIMEOUT;PROCESSORS;LABELS" "COMMAND" ${ARGN})
  if(NOT T_LABELS IN_LIST DELASSUS_TEST_LABELS)
    message(FATAL_ERROR "delassus_test(${T_NAME}): LABELS '${T_LABELS}' must be one of ${DELASSUS_TEST_LABELS}")
  endif()
  add_test(NAME ${T_NAME} COMMAND ${T_COMMAND} WORKING_DIRECTORY ${CMAKE_BINARY_DIR})
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  # Open MPI 4 keeps every singleton's session directory under one <tmp>/ompi.<host>.<uid>/jf.0,
  # which a finishing process removes while another creates its own: parallel tests then fail in
  # MPI_Init ("A call to mkdir was unable to create the desired directory", open-mpi/ompi#8510).
  # Each test gets its own base (short, under /tmp: Unix socket paths are limited to 108 bytes).
  string(MD5 tmp_hash "${CMAKE_BINARY_DIR}/${T_NAME}")
  string(SUBSTRING ${tmp_hash} 0 12 tmp_hash)
  set_tests_properties(${T_NAME} PROPERTIES ENVIRONMENT
                       "${DELASSUS_TEST_ENV};OMPI_MCA_orte_tmpdir_base=/tmp/delassus-ompi/${tmp_hash}"
                       TIMEOUT ${T_TIMEOUT})
  set_tests_properties(${T_NAME} PROPERTIES LABELS ${T_LABELS})
  if(T_PROCESSORS)
    set_tests_properties(${T_NAME} PROPERTIES PROCESSORS ${T_PROCESSORS})
  endif()
endfunction()

# delassus_gtest(target sources...): a GoogleTest executable with PETSc initialised by
# tests/gtest_petsc_main.cpp; each TEST becomes a CTest test labelled unit. Suites named
# *MultiRank compare runs on different numbers of ranks: they are left out here and run only
# under mpiexec (a delassus_test labelled mpi with --gtest_filter=...MultiRank.*).
function(delassus_gtest target)
  add_executable(${target} ${ARGN} ${CMAKE_SOURCE_DIR}/tests/gtest_petsc_main.cpp)
  target_link_libraries(${target} PRIVATE delassus_run GTest::gtest)
  # Discovery at test time (not build time): MPI start-up under the sanitizers is slow and
  # needs the test environment (ASAN_OPTIONS, Open MPI as root).
  # CMake 3.25's gtest_discover_tests splits a list-valued ENVIRONMENT into separate properties,
  # so the test environment is set by tests/gtest_petsc_main.cpp itself (and data paths are
  # compile definitions).
  gtest_discover_tests(${target} WORKING_DIRECTORY ${CMAKE_BINARY_DIR} DISCOVERY_MODE PRE_TEST
                       DISCOVERY_TIMEOUT 120 TEST_FILTER -*MultiRank.*
                       PROPERTIES TIMEOUT 300 LABELS unit)
endfunction()

file(GLOB DELASSUS_TEST_AREAS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/CMakeLists.txt)
foreach(area ${DELASSUS_TEST_AREAS})
  get_filename_component(dir ${area} DIRECTORY)
  add_subdirectory(${dir})
endforeach()
