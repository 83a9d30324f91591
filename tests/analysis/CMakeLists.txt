# tools/sb-analyze on synthetic split-bottom files with known fields (no simulator needed).
foreach(part Recovery Series Errors)
  delassus_test(NAME analysis.sb_analyze.${part}
                COMMAND ${DELASSUS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_sb_analyze.py ${part}
                LABELS unit TIMEOUT 180)
endforeach()
