# The program under mpiexec: an error on one rank or on all ends the job promptly with one line.
add_executable(fail_fast fail_fast.cpp)
target_link_libraries(fail_fast PRIVATE delassus_app)
foreach(n 2 3)
  delassus_test(NAME mpi.fail_fast.n${n}
                COMMAND ${DELASSUS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_fail_fast.py --ranks ${n}
                        --mpiexec ${MPIEXEC_EXECUTABLE} --fail-fast $<TARGET_FILE:fail_fast>
                        --delassus $<TARGET_FILE:delassus> --out ${CMAKE_CURRENT_BINARY_DIR}/fail_fast_n${n}
                LABELS mpi PROCESSORS 2 TIMEOUT 240)
endforeach()

# Checkpoints of a run on N ranks: restart on N ranks bit-identical, on one rank valid.
foreach(n 2 3)
  delassus_test(NAME mpi.restart.n${n}
                COMMAND ${DELASSUS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_restart.py --ranks ${n}
                        --mpiexec ${MPIEXEC_EXECUTABLE} --delassus $<TARGET_FILE:delassus>
                        --out ${CMAKE_CURRENT_BINARY_DIR}/restart_n${n}
                LABELS mpi PROCESSORS 2 TIMEOUT 300)
endforeach()

# nsgs across ranks on three shear steps of the prepared tiny split-bottom cell: the one-rank
# solution, in at most 3x its sweeps.
foreach(n 2 3)
  delassus_test(NAME mpi.nsgs.n${n}
                COMMAND ${DELASSUS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/check_nsgs.py --ranks ${n}
                        --mpiexec ${MPIEXEC_EXECUTABLE} --delassus $<TARGET_FILE:delassus>
                        --out ${CMAKE_CURRENT_BINARY_DIR}/nsgs_n${n}
                LABELS mpi PROCESSORS 2 TIMEOUT 300)
  set_tests_properties(mpi.nsgs.n${n} PROPERTIES FIXTURES_REQUIRED sb_prepared)
endforeach()
