# tools/sb-analyze on synthetic split-bottom files with known fields (no simulator needed).
foreach(part Recovery Series StoredSeries StoredRobust Robust Transient Stationarity PowerLawShape HeightRatio Report Errors)
  delassus_test(NAME analysis.sb_analyze.${part}
                COMMAND ${DELASSUS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_sb_analyze.py ${part}
                LABELS unit TIMEOUT 180)
endforeach()
# delassus_tools.sb.lammps (tools/bench-shear's LAMMPS deck parameters and readers), no LAMMPS needed.
delassus_test(NAME analysis.sb_lammps COMMAND ${DELASSUS_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/test_sb_lammps.py
              LABELS unit TIMEOUT 60)
