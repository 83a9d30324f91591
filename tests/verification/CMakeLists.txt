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
