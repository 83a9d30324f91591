# The time step against closed-form answers (cases/verification/*.yaml, checks in verify.py).
foreach(case sphere-at-rest column sliding incline dt-convergence collision periodic packing packing-gravity)
  string(REPLACE "-" "_" case_ ${case})
  delassus_test(NAME verification.${case}
                COMMAND ${DELASSUS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/verify.py Verification.test_${case_}
                LABELS system TIMEOUT 600)
endforeach()
delassus_test(NAME verification.bad-input COMMAND ${DELASSUS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/bad_input.py
              LABELS system)
delassus_test(NAME verification.help COMMAND ${DELASSUS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/help.py LABELS system)

# The same closed form with the particles decomposed over 2 and 3 ranks (oversubscribed, nsgs
# across ranks): a column of spheres on a plane. (A column crossing slab faces and the periodic
# boundary is tests/decomp's, the piston packing's force balance too; nsgs on a dense shear step
# tests/mpi's mpi.nsgs.)
foreach(case column)
  string(REPLACE "-" "_" case_ ${case})
  foreach(n 2 3)
    delassus_test(NAME mpi.verification.${case}.n${n}
                  COMMAND ${DELASSUS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/verify.py --ranks ${n} --mpiexec ${MPIEXEC_EXECUTABLE}
                          Verification.test_${case_}
                  LABELS mpi PROCESSORS 2 TIMEOUT 600)
  endforeach()
endforeach()
