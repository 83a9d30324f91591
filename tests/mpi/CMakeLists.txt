# mpi_script_test(NAME SCRIPT TIMEOUT [extra arguments]): tests/mpi/SCRIPT.py on 2 and 3 ranks as
# mpi.NAME.n2/n3, with the options harness.mpi_parser reads.
function(mpi_script_test name script timeout)
  foreach(n 2 3)
    delassus_test(NAME mpi.${name}.n${n}
                  COMMAND ${DELASSUS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/${script}.py --ranks ${n}
                          --mpiexec ${MPIEXEC_EXECUTABLE} --delassus $<TARGET_FILE:delassus>
                          --out ${CMAKE_CURRENT_BINARY_DIR}/${name}_n${n} ${ARGN}
                  LABELS mpi PROCESSORS 2 TIMEOUT ${timeout})
  endforeach()
endfunction()

# The program under mpiexec: an error on one rank or on all ends the job promptly with one line.
add_executable(fail_fast fail_fast.cpp)
target_link_libraries(fail_fast PRIVATE delassus_app)
mpi_script_test(fail_fast check_fail_fast 240 --fail-fast $<TARGET_FILE:fail_fast>)

# Checkpoints of a run on N ranks: restart on N ranks bit-identical, on one rank valid.
mpi_script_test(restart check_restart 300)

# nsgs across ranks on three shear steps of the prepared tiny split-bottom cell: the one-rank
# solution, in at most 1.5x its sweeps.
mpi_script_test(nsgs check_nsgs 300)
