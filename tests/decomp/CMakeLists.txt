# The decomposition of the particles over ranks (src/engine/decomp): ownership and ghost sets
# against a brute-force computation, migration across slab faces and the periodic boundary
# keeping identity, contacts and impulses. On one rank (each test) and under mpiexec -n 2, -n 3.
delassus_gtest(decomp_unit test_decomp.cpp)
foreach(n 2 3)
  delassus_test(NAME mpi.decomp.n${n}
                COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${n} $<TARGET_FILE:decomp_unit>
                LABELS mpi PROCESSORS 2 TIMEOUT 120)
endforeach()
