# FCLIB in/out (round trip, also under mpiexec -n 2), delassus-fc's command line and errors,
# a simulation step dumped and re-solved, and the study tools fc-compare / fc-history.
delassus_gtest(fclib_io test_fclib_io.cpp)
delassus_test(NAME fclib_io_mpi2
              COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} 2 $<TARGET_FILE:fclib_io>
              LABELS mpi PROCESSORS 2 TIMEOUT 120)
target_compile_definitions(fclib_io PRIVATE DELASSUS_FCLIB_DIR_DEFAULT="${DELASSUS_FCLIB_DIR}")
delassus_test(NAME fclib_dump_resolve
              COMMAND ${DELASSUS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_dump.py --delassus $<TARGET_FILE:delassus>
                      --delassus-fc $<TARGET_FILE:delassus-fc> --case ${CMAKE_SOURCE_DIR}/cases/verification/fc-dump.yaml
                      --out ${CMAKE_CURRENT_BINARY_DIR}/fc-dump
              LABELS system TIMEOUT 240)
delassus_test(NAME delassus_fc_cli
              COMMAND ${DELASSUS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_cli.py --delassus-fc $<TARGET_FILE:delassus-fc>
                      --fclib-dir ${DELASSUS_FCLIB_DIR} --out ${CMAKE_CURRENT_BINARY_DIR}/cli
              LABELS system TIMEOUT 240)
delassus_test(NAME fc_study_tools
              COMMAND ${DELASSUS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_tools.py --delassus-fc $<TARGET_FILE:delassus-fc>
                      --fclib-dir ${DELASSUS_FCLIB_DIR} --tools ${CMAKE_SOURCE_DIR}/tools --out ${CMAKE_CURRENT_BINARY_DIR}/tools
              LABELS system TIMEOUT 240)
