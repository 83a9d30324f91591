# The decomposition of the particles over ranks (src/engine/decomp): ownership and ghost sets
# against a brute-force computation, migration across slab faces and the periodic boundary
# keeping identity, contacts and impulses (decomp_unit); the time step on a decomposed world
# against closed forms and the one-rank step (step_unit). On one rank (each test) and under
# mpiexec -n 2, -n 3.
delassus_gtest(decomp_unit test_decomp.cpp)
delassus_gtest(step_unit test_step_decomp.cpp)
foreach(area decomp step)
  foreach(n 2 3)
    delassus_test(NAME mpi.${area}.n${n}
                  COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${n} $<TARGET_FILE:${area}_unit>
                  LABELS mpi PROCESSORS 2 TIMEOUT 120)
  endforeach()
endforeach()
